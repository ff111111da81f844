"""Run a function over chunks of designs: in this process, on joblib processes, or on a
Dask cluster -- with the same chunks, so with the same results, bit for bit.

Every parallel study of the package reduces to one pattern: a pure, module-level function
of plain inputs (the batch engine's ``evaluate_rows``, the robust damper's
``evaluate_case_grid``, a DoE chunk) applied to chunks of a table, the results
concatenated in chunk order. :func:`map_chunks` is that pattern with three executors:

- serial (``n_jobs=1``, no client): a loop in this process;
- joblib processes (``n_jobs=k`` or ``-1``): ``joblib.Parallel`` -- which also follows
  ``joblib.parallel_config``, so a study run inside
  ``with joblib.parallel_config(backend="dask"):`` (a ``dask.distributed.Client`` open)
  goes to the cluster unchanged, even with the default ``n_jobs=1``;
- a Dask cluster (``client=``, a ``dask.distributed.Client``): one task per chunk,
  the arguments shared by every chunk sent to the workers once.

Chunks are the unit of scheduling. A task costs milliseconds to schedule (measured in
benchmarks/benchmark_parallel.py) while the vectorised engine evaluates a design in a
configuration in about 0.2 ms: send hundreds to thousands of designs per task
(:data:`DEFAULT_CHUNK_SIZE`). The chunking must not depend on the executor -- a study
chunks its table once (:func:`chunk_slices`) and hands the same chunks to any executor --
so serial, joblib and Dask runs return identical arrays.

:func:`imap_chunks` is the streaming form: results in chunk order while at most
``max_in_flight`` chunks are pending, so a study of 10^6 designs holds only a few chunks
in memory (:mod:`microscope_support.studies.doe` writes them to Parquet one by one).

Faults (issue 19):

- *A lost worker costs time, never results.* On a Dask cluster every task carries what it
  needs to be run again: the chunk is part of the task (not scattered to one worker, whose
  loss would lose it for good), and the arguments shared by every chunk are the result of a
  task of their own, which the scheduler recomputes if every worker holding it dies. When a
  worker dies, the scheduler sends its tasks to another worker; as the chunks are pure
  functions of their inputs, the results are the same bit for bit (tests/test_faults.py
  kills a worker in every study that takes ``client=``).
- A task that kills *every* worker it lands on (a chunk that needs more memory than a worker
  has, a crash in compiled code) is given up after ``distributed.scheduler.allowed-failures``
  (default 3) lost workers; Dask then raises ``KilledWorker``, which becomes
  :class:`WorkersLostError`, saying what happened and what to do.
- *Ctrl-C* stops a study within a chunk's time: the chunks not yet started are not sent,
  those pending are cancelled (Dask) or their processes stopped (joblib), and the
  :class:`StudyInterrupted` raised (a ``KeyboardInterrupt``) says how many chunks had
  finished.
"""

from __future__ import annotations

import collections
import itertools
import math
from collections.abc import Callable, Iterable, Iterator, Sequence, Sized

import numpy as np

__all__ = [
    "DEFAULT_CHUNK_SIZE",
    "WorkersLostError",
    "StudyInterrupted",
    "MissingExtraError",
    "require",
    "chunk_slices",
    "split_rows",
    "map_chunks",
    "imap_chunks",
    "concatenate",
    "executor_name",
    "joblib_uses_dask",
    "n_workers",
    "predicted_seconds",
]

#: Designs per task: at ~0.2 ms per design and configuration a chunk of 512 designs in six
#: configurations is ~0.6 s of work against milliseconds of scheduling.
DEFAULT_CHUNK_SIZE = 512


class WorkersLostError(RuntimeError):
    """A chunk of a study was lost with every Dask worker that ran it (Dask's
    ``KilledWorker``): not a transient fault, the study cannot go on.

    Attributes ``task`` (the Dask key), ``allowed_failures`` (the scheduler's limit),
    ``chunks_done`` and ``chunks_total`` (``None`` when not known).
    """

    def __init__(self, message: str, task=None, allowed_failures=None, chunks_done=None, chunks_total=None):
        super().__init__(message)
        self.task, self.allowed_failures = task, allowed_failures
        self.chunks_done, self.chunks_total = chunks_done, chunks_total


class StudyInterrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) during a study: a ``KeyboardInterrupt`` that says how far it got.

    Attributes ``chunks_done`` and ``chunks_total`` (``None`` when the chunks were a
    generator of unknown length).
    """

    def __init__(self, message: str, chunks_done: int = 0, chunks_total: int | None = None):
        super().__init__(message)
        self.chunks_done, self.chunks_total = chunks_done, chunks_total

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else "interrupted"


class MissingExtraError(ImportError):
    """A study needs a package of one of microscope_support's extras that is not installed."""


def require(module: str, extra: str, what: str):
    """``import module``, or a :class:`MissingExtraError` naming the extra to install.

    Parameters
    ----------
    module : str
        The module to import.
    extra : str
        The package's extra that installs it.
    what : str
        What needs it (for the message).
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as error:
        missing = getattr(error, "name", None) or module.split(".")[0]
        raise MissingExtraError(
            f"{what} needs {missing}, which is not installed; it is part of the "
            f"{extra!r} extra: pip install 'microscope_support[{extra}]'"
        ) from None


def _chunks_text(done: int, total: int | None) -> str:
    return f"{done} of {total} chunks" if total is not None else f"{done} chunks"


def _interrupted(done: int, total: int | None) -> StudyInterrupted:
    return StudyInterrupted(
        f"study interrupted (Ctrl-C) after {_chunks_text(done, total)} had finished; "
        "the pending chunks were cancelled and no result was returned",
        done,
        total,
    )


def _is_killed_worker(error: BaseException) -> bool:
    return type(error).__name__ == "KilledWorker" and type(error).__module__.startswith("distributed")


def _workers_lost(error: BaseException, done: int, total: int | None) -> WorkersLostError:
    task = getattr(error, "task", None)
    allowed = getattr(error, "allowed_failures", None)
    died = "" if allowed is None else f" ({allowed + 1} workers died running it)"
    limit = "" if allowed is None else f" = {allowed}"
    return WorkersLostError(
        f"a chunk of the study (Dask task {task!r}) killed every worker that ran it{died}, so Dask gave it up "
        f"(distributed.scheduler.allowed-failures{limit}); {_chunks_text(done, total)} had finished. A task "
        "that kills each worker it lands on is not a lost node: most often the chunk needs more memory than a "
        "worker has (use a smaller chunk_size, or give the workers more memory), or the workers run another "
        "version of microscope_support or numpy/scipy than the client; see the workers' logs. If workers were "
        "lost for other reasons (pre-empted nodes, wall-time limits), raise the limit where the scheduler starts: "
        "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES=10, or "
        "dask.config.set({'distributed.scheduler.allowed-failures': 10}) before creating the cluster.",
        task,
        allowed,
        done,
        total,
    )


def _check_int(name: str, value, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} = {value!r} must be an integer >= {minimum}")
    return int(value)


def _check_n_jobs(n_jobs) -> int:
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs == 0 or n_jobs < -1:
        raise ValueError(f"n_jobs = {n_jobs!r} must be a positive integer or -1 (all cores)")
    return int(n_jobs)


def _check_client(client):
    if client is not None and not (hasattr(client, "submit") and hasattr(client, "scatter")):
        raise TypeError(f"client must be a dask.distributed.Client (or None), got {type(client).__name__}")
    return client


def chunk_slices(n_rows: int, chunk_size: int = DEFAULT_CHUNK_SIZE) -> list[slice]:
    """Slices of ``chunk_size`` consecutive rows covering ``range(n_rows)`` (the last may be
    shorter). The same for every executor: the chunking is part of the study, not of the
    machine.

    Parameters
    ----------
    n_rows : int
        Rows of the table (>= 0).
    chunk_size : int
        Rows per chunk (>= 1).
    """
    n_rows = _check_int("n_rows", n_rows, 0)
    chunk_size = _check_int("chunk_size", chunk_size)
    return [slice(start, min(start + chunk_size, n_rows)) for start in range(0, n_rows, chunk_size)]


def split_rows(values, chunk_size: int = DEFAULT_CHUNK_SIZE) -> list:
    """``values`` (an array or sequence) cut into chunks of ``chunk_size`` rows.

    Parameters
    ----------
    values : array or sequence
        The rows to cut.
    chunk_size : int
        Rows per chunk (>= 1).
    """
    return [values[s] for s in chunk_slices(len(values), chunk_size)]


def joblib_uses_dask() -> bool:
    """Whether the active joblib backend (``joblib.parallel_config``) is Dask's."""
    try:
        from joblib.parallel import get_active_backend
    except ImportError:  # pragma: no cover - joblib is a dependency of the studies
        return False
    backend, _ = get_active_backend()
    return type(backend).__name__ == "DaskDistributedBackend"


def executor_name(n_jobs: int = 1, client=None) -> str:
    """Which executor :func:`map_chunks` uses: ``"dask"``, ``"joblib-dask"``, ``"joblib"``
    or ``"serial"``.

    Parameters
    ----------
    n_jobs : int
        joblib worker processes (1: this process).
    client : dask.distributed.Client, optional
        A Dask cluster.
    """
    n_jobs = _check_n_jobs(n_jobs)
    if _check_client(client) is not None:
        return "dask"
    if joblib_uses_dask():
        return "joblib-dask"
    return "serial" if n_jobs == 1 else "joblib"


def n_workers(n_jobs: int = 1, client=None) -> int:
    """Workers (threads of the Dask cluster, or joblib processes) an executor runs on.

    Parameters
    ----------
    n_jobs : int
        joblib worker processes (1: this process; -1: all cores).
    client : dask.distributed.Client, optional
        A Dask cluster (its threads are counted).
    """
    name = executor_name(n_jobs, client)
    if name == "dask":
        return max(1, sum(client.nthreads().values()))
    if name == "serial":
        return 1
    from joblib import effective_n_jobs

    return max(1, int(effective_n_jobs(-1 if name == "joblib-dask" else n_jobs)))


def imap_chunks(
    function: Callable,
    chunks: Iterable,
    *,
    args: Sequence = (),
    kwargs: dict | None = None,
    chunk_argument: int = 0,
    n_jobs: int = 1,
    client=None,
    max_in_flight: int | None = None,
) -> Iterator:
    """``function(*args[:k], chunk, *args[k:], **kwargs)`` for each chunk (k =
    ``chunk_argument``), yielded in chunk order.

    Parameters
    ----------
    function : callable
        A module-level (picklable) function.
    chunks : iterable
        The chunks (may be a generator: read as tasks are sent).
    args, kwargs
        Arguments shared by every chunk (sent to a Dask cluster once, not per task).
    chunk_argument : int
        Position of the chunk among the positional arguments (0: first), so that an
        existing pure function runs unchanged: ``evaluate_rows(names, values, ...)`` with
        ``chunk_argument=1``, ``evaluate_case_grid(design, m2_kg, tunings, cases)`` with 3.
    n_jobs : int
        joblib worker processes (1: this process; -1: all cores). Ignored with ``client``.
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    max_in_flight : int, optional
        Chunks sent but not yet yielded (default twice the workers): bounds the memory of a
        streaming study. Results are yielded in chunk order whatever order they finish in.

    Raises
    ------
    StudyInterrupted
        On Ctrl-C while a chunk is computed or awaited (the pending chunks cancelled).
    WorkersLostError
        When Dask gave up a chunk that killed every worker it ran on.
    """
    total = len(chunks) if isinstance(chunks, Sized) else None
    return _guarded(_imap_chunks(function, chunks, args, kwargs, chunk_argument, n_jobs, client, max_in_flight), total)


def _guarded(results: Iterator, total: int | None) -> Iterator:
    """``results`` passed through, Ctrl-C and Dask's ``KilledWorker`` turned into the
    package's errors (with the count of chunks finished)."""
    done = 0
    try:
        for result in results:
            done += 1
            yield result
    except StudyInterrupted:
        raise
    except KeyboardInterrupt:
        raise _interrupted(done, total) from None
    except Exception as error:
        if _is_killed_worker(error):
            raise _workers_lost(error, done, total) from error
        raise
    finally:
        close = getattr(results, "close", None)
        if close is not None:
            close()  # cancels the pending futures / stops joblib's workers now


def _chunk_position(chunk_argument, args: tuple) -> int:
    """``chunk_argument`` checked: the position among ``args`` where the chunk goes."""
    if (
        isinstance(chunk_argument, bool)
        or not isinstance(chunk_argument, (int, np.integer))
        or not 0 <= chunk_argument <= len(args)
    ):
        raise ValueError(
            f"chunk_argument = {chunk_argument!r} must be an integer in 0..{len(args)} "
            "(a position among the positional arguments)"
        )
    return int(chunk_argument)


def _imap_chunks(function, chunks, args, kwargs, chunk_argument, n_jobs, client, max_in_flight) -> Iterator:
    kwargs = dict(kwargs or {})
    args = tuple(args)
    n_jobs = _check_n_jobs(n_jobs)
    client = _check_client(client)
    k = _chunk_position(chunk_argument, args)
    name = executor_name(n_jobs, client)
    workers = n_workers(n_jobs, client)
    in_flight = 2 * workers if max_in_flight is None else _check_int("max_in_flight", max_in_flight)
    if name == "serial":
        for chunk in chunks:
            yield function(*args[:k], chunk, *args[k:], **kwargs)
        return
    if name == "dask":
        yield from _dask_imap(client, function, chunks, args, kwargs, k, in_flight)
        return
    from joblib import Parallel, delayed

    parallel = Parallel(
        n_jobs=-1 if name == "joblib-dask" else n_jobs, return_as="generator", pre_dispatch=str(in_flight)
    )
    yield from parallel(delayed(function)(*args[:k], chunk, *args[k:], **kwargs) for chunk in chunks)


def _apply_chunk(chunk, function, position: int, args: tuple, kwargs: dict):
    """``function`` with ``chunk`` inserted at ``position`` of ``args`` (runs on a worker)."""
    return function(*args[:position], chunk, *args[position:], **kwargs)


def _identity(value):
    return value


def _share(client, args: tuple, kwargs: dict):
    """The arguments shared by every chunk, sent to the cluster once: each the result of a
    task of its own (one future each) that the chunks' tasks depend on.

    Not ``client.scatter``: scattered data live only on the workers that hold them and are
    lost with them, and the tasks that need them then fail ("lost dependencies"); a task's
    result the scheduler can compute again. ``pure=False``: a content-hashed key would be
    the same for the same arguments in the next call (an optimiser's next population), and
    that call's tasks would lose their data when this call releases the key."""
    shared_args = client.submit(_identity, args, pure=False) if args else ()
    shared_kwargs = client.submit(_identity, kwargs, pure=False) if kwargs else {}
    return shared_args, shared_kwargs


def _cancel(client, futures) -> None:
    futures = [f for f in futures if hasattr(f, "cancel")]
    if futures:
        try:
            client.cancel(futures)
        except Exception:  # pragma: no cover - the client is closing: nothing left to cancel
            pass


def _dask_imap(client, function, chunks, args, kwargs, k: int, in_flight: int) -> Iterator:
    shared_args, shared_kwargs = _share(client, args, kwargs)

    def submit(chunk):
        return client.submit(_apply_chunk, chunk, function, k, shared_args, shared_kwargs, pure=False)

    pending: collections.deque = collections.deque()
    iterator = iter(chunks)
    try:
        for chunk in itertools.islice(iterator, in_flight):
            pending.append(submit(chunk))
        while pending:
            result = pending.popleft().result()
            for chunk in itertools.islice(iterator, 1):
                pending.append(submit(chunk))
            yield result
    finally:
        _cancel(client, list(pending) + [shared_args, shared_kwargs])


def _dask_map(client, function, chunks, args, kwargs, k: int) -> list:
    """Every chunk submitted in one batch (``client.map``; each chunk inside its task, so
    that a task lost with its worker can run again elsewhere) and the results gathered in
    one call."""
    chunks = list(chunks)
    if not chunks:
        return []
    shared_args, shared_kwargs = _share(client, args, kwargs)
    futures = client.map(
        _apply_chunk, chunks, function=function, position=k, args=shared_args, kwargs=shared_kwargs, pure=False
    )
    try:
        return client.gather(futures)
    except KeyboardInterrupt:
        raise _interrupted(sum(f.status == "finished" for f in futures), len(futures)) from None
    except Exception as error:
        if _is_killed_worker(error):
            raise _workers_lost(error, sum(f.status == "finished" for f in futures), len(futures)) from error
        raise
    finally:
        _cancel(client, futures + [shared_args, shared_kwargs])


def map_chunks(
    function: Callable,
    chunks: Iterable,
    *,
    args: Sequence = (),
    kwargs: dict | None = None,
    chunk_argument: int = 0,
    n_jobs: int = 1,
    client=None,
    max_in_flight: int | None = None,
) -> list:
    """The results of :func:`imap_chunks` as a list, in chunk order.

    A drop-in for a study's ``joblib.Parallel(n_jobs)(delayed(f)(a, chunk, b) for chunk in
    chunks)``: ``map_chunks(f, chunks, args=(a, b), chunk_argument=1, n_jobs=n_jobs,
    client=client)``. With a Dask client every chunk is submitted at once unless
    ``max_in_flight`` is given (then they are streamed through :func:`imap_chunks`).

    Parameters
    ----------
    function, chunks, args, kwargs, chunk_argument, n_jobs, client, max_in_flight
        As in :func:`imap_chunks`.
    """
    if _check_client(client) is not None and max_in_flight is None:
        args, kwargs = tuple(args), dict(kwargs or {})
        return _dask_map(client, function, chunks, args, kwargs, _chunk_position(chunk_argument, args))
    return list(
        imap_chunks(
            function,
            chunks,
            args=args,
            kwargs=kwargs,
            chunk_argument=chunk_argument,
            n_jobs=n_jobs,
            client=client,
            max_in_flight=max_in_flight,
        )
    )


def concatenate(results: Sequence, axis: int = 0, empty_shape: tuple | None = None) -> np.ndarray:
    """Chunk results (arrays) joined along ``axis``; ``empty_shape`` for no chunks at all.

    Parameters
    ----------
    results : sequence of arrays
        The chunks' results, in chunk order.
    axis : int
        Axis to join along.
    empty_shape : tuple, optional
        Shape of the result when there are no chunks.
    """
    results = list(results)
    if not results:
        if empty_shape is None:
            raise ValueError("no chunk results and no empty_shape to return")
        return np.empty(empty_shape)
    return np.concatenate(results, axis=axis)


def predicted_seconds(
    n_evaluations: float,
    seconds_per_evaluation: float,
    workers: int,
    n_tasks: int | None = None,
    task_overhead_s: float = 0.0,
) -> float:
    """Wall time predicted for ``n_evaluations`` on ``workers`` workers: the work divided
    evenly, the last round of tasks possibly part-empty, plus the scheduling overhead of the
    tasks spread over the workers.

    Parameters
    ----------
    n_evaluations : float
        Model evaluations (designs x configurations).
    seconds_per_evaluation : float
        Measured cost of one evaluation on one worker [s].
    workers : int
        Workers running at once.
    n_tasks : int, optional
        Tasks the work is split into (default: the work divided evenly, no rounds or overhead).
    task_overhead_s : float
        Scheduling cost of one task [s].
    """
    workers = _check_int("workers", workers)
    if not (seconds_per_evaluation >= 0 and n_evaluations >= 0):
        raise ValueError("n_evaluations and seconds_per_evaluation must be >= 0")
    if n_tasks is None:
        return n_evaluations * seconds_per_evaluation / workers
    n_tasks = _check_int("n_tasks", n_tasks)
    per_task = n_evaluations / n_tasks * seconds_per_evaluation + task_overhead_s
    return math.ceil(n_tasks / workers) * per_task
