"""A design of experiments (section 2.1.4) of any size, streamed to a Parquet file.

Section 2.1.4 names three methods of Adams's parametric analysis: the design study (one
variable at a time, :mod:`.sweeps`), the *design of experiments* -- "the effect of varying
several design variables simultaneously" -- and optimisation (:mod:`.optimisation`). Here
a DoE samples the chapter 4 study box of the 44 variables of Table 4.2 (relative ranges
about the design's values, tied variables moving with their leader; ``sweeps.study_range``)
with a scrambled Sobol sequence (or seeded uniform random numbers), evaluates every design
in the chosen configurations with the batch engine, and writes the results to a Parquet
file chunk by chunk:

- each chunk *generates its own designs* from (seed, first row, number of rows) -- a Sobol
  sequence fast-forwarded to its first row -- so a task carries a few numbers, not a table,
  and a chunk computed on any worker is the same;
- the client writes each chunk as one row group as soon as it (and every chunk before it)
  is done, with at most ``max_in_flight`` chunks pending (:func:`.parallel.imap_chunks`):
  memory stays bounded whatever the number of designs (tests/test_parallel_dask.py: the
  peak of 10^5 designs is that of 10^4);
- the file holds one row per design: ``design`` (the row number in the sequence), the
  sampled variables (SI units), and ``<measure>_config<k>`` for every measure of the engine
  and configuration; the plan of the DoE (method, seed, variables and ranges, the design's
  values, reading, configurations, objective, force, number of designs, chunk size, package
  version) is stored in the Parquet schema's metadata (:func:`read_doe_metadata`).

**Surviving a kill; resuming** (issue 19). While a DoE runs, ``path`` does not exist yet:
each chunk is written as a Parquet file of its own (one row group) into the folder
``<path>.parts/`` -- first as ``rows-<start>-<stop>.parquet.tmp``, flushed to disk, then
renamed to ``rows-<start>-<stop>.parquet`` (``os.replace``: atomic), so a part is either
complete or absent under its final name whatever moment the process is killed at (a kill
while a part is written leaves only its ``.tmp``). Every part carries the plan in its schema
metadata. When every chunk is there, the parts are copied in order, as row groups, into
``<path>.partial``, which is renamed to ``path``; then the folder is removed. So at every
moment the work done is readable: ``path`` once finished, the parts before
(:func:`read_doe` reads them, with a warning). One file per chunk was chosen over a single
file whose footer is rewritten after each row group because a kill while appending leaves
such a file unreadable until repaired; the cost is the final copy (the parts are written
uncompressed, read back and compressed once), a few per cent of a run in one configuration
and less in more.

``run_doe(path, ..., resume=True)`` continues an unfinished run: it checks that the plan
stored in the parts is the one asked for (refusing with :class:`DoEResumeError`, which names
every field that differs, stored against asked), keeps every complete part, deletes a
``.tmp`` or unreadable one, computes only the missing chunks and assembles the same file as
an uninterrupted run, row for row (each chunk makes its own designs from the seed and its
first row). A finished ``path`` with the same plan is left as it is; with nothing to resume
the run starts from the beginning. Ctrl-C raises :class:`DoEInterrupted`, which says how
many designs are saved and how to resume.

The engine's cost is about 0.2 ms per design and configuration without S (eq. 2.1.2), about
four times more with it (``objective``).
"""

from __future__ import annotations

import json
import math
import os
import re
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from microscope_support.design import Design, load_design, variable_names
from microscope_support.model.matrices import check_configurations
from microscope_support import parallel

__all__ = [
    "SAMPLING_METHODS",
    "DoESpec",
    "doe_spec",
    "sample_rows",
    "evaluate_chunk",
    "run_doe",
    "DoEResult",
    "DoEResumeError",
    "DoEInterrupted",
    "UnfinishedDoEWarning",
    "parts_folder",
    "read_doe",
    "read_doe_metadata",
    "predicted_doe_seconds",
]

#: How the study box is sampled.
SAMPLING_METHODS = ("sobol", "random")

#: Default designs per task (and per Parquet row group).
DEFAULT_CHUNK_SIZE = 2048


def _engine():
    """The batch engine's ``evaluate_rows`` and ``MEASURES`` (dynamics.engine, or the
    studies module that held them before the engine moved)."""
    try:
        from microscope_support.dynamics.engine import MEASURES, evaluate_rows
    except ImportError:  # pragma: no cover - before the refactor
        from microscope_support.studies.sweeps import MEASURES, evaluate_rows
    return evaluate_rows, MEASURES


@dataclass(frozen=True)
class DoESpec:
    """Everything a chunk needs to make and evaluate its designs (plain values, picklable).

    ``names`` are every design variable; ``base`` the design's row; ``variables`` the sampled
    variables (the leaders of Table 4.2's ties) with ``bounds`` (low, high) and ``targets``
    (the columns each one sets: itself and its tied followers).

    Parameters
    ----------
    names, base : tuple
        Every design variable, and the design's row.
    variables, bounds, targets : tuple
        The sampled variables, their (low, high) and the columns each one sets.
    method : str
        Sampling method (:data:`SAMPLING_METHODS`).
    seed : int
        Seed of the sample.
    configurations : tuple of int
        Configurations evaluated.
    reading : str
        The model reading.
    objective : bool or tuple of int
        S in every configuration, none, or in these.
    force_n : tuple of 3 float or None
        The held force [N] (None: each design's Fx, Fy, Fz).
    """

    names: tuple
    base: tuple
    variables: tuple
    bounds: tuple
    targets: tuple
    method: str
    seed: int
    configurations: tuple
    reading: str
    objective: bool | tuple[int, ...]
    force_n: tuple | None

    def metadata(self) -> dict:
        return {
            "method": self.method,
            "seed": self.seed,
            "variables": list(self.variables),
            "bounds": [list(b) for b in self.bounds],
            "configurations": list(self.configurations),
            "reading": self.reading,
            "objective": self.objective if isinstance(self.objective, bool) else sorted(self.objective),
            "force_n": None if self.force_n is None else list(self.force_n),
        }


def doe_spec(
    design: Design | None = None,
    *,
    variables=None,
    configurations=(4,),
    method: str = "sobol",
    seed: int = 0,
    objective=False,
    force_n=None,
) -> DoESpec:
    """The plan of a DoE: which variables over which ranges, how sampled, where evaluated.

    Parameters
    ----------
    design : Design, optional
        Centre of the relative ranges and values of the variables not sampled (default
        Table 2.2, literal reading).
    variables : sequence of str, optional
        Variables of Table 4.2 to sample (default all 44); a tied follower (``TOz``) cannot
        be given, it moves with its leader.
    configurations : int or sequence of int
        Table 2.1 numbers.
    method : {"sobol", "random"}
        Scrambled Sobol sequence (``scipy.stats.qmc.Sobol``) or uniform random numbers.
    seed : int
        Seed of the scrambling / the random numbers.
    objective : bool or collection of int
        Compute S (eq. 2.1.2) in every configuration, none (default) or those given.
    force_n : (3,) sequence, optional
        Force at the microscope [N] (default the design's).
    """
    from microscope_support.studies.sweeps import study_range, study_variables, with_ties

    design = design or load_design()
    if not isinstance(design, Design):
        raise TypeError(f"design must be a Design (from load_design()), got {type(design).__name__}")
    if method not in SAMPLING_METHODS:
        raise ValueError(f"method = {method!r} is not one of {SAMPLING_METHODS}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed = {seed!r} must be an integer >= 0")
    names = tuple(variable_names())
    chosen = list(study_variables().index) if variables is None else list(variables)
    if not chosen:
        raise ValueError("variables is empty: give one or more of Table 4.2's variables")
    bounds = tuple(tuple(float(v) for v in study_range(name, design)) for name in chosen)  # checks the names
    targets = tuple(tuple(names.index(t) for t in with_ties({name: 0.0})) for name in chosen)
    configurations = check_configurations(configurations)
    if not isinstance(objective, (bool, np.bool_)):
        objective = tuple(sorted(check_configurations(tuple(objective))))
    force = None if force_n is None else tuple(float(f) for f in np.asarray(force_n, dtype=float).reshape(3))
    return DoESpec(
        names,
        tuple(float(design[n]) for n in names),
        tuple(chosen),
        bounds,
        targets,
        method,
        int(seed),
        configurations,
        design.reading,
        bool(objective) if isinstance(objective, (bool, np.bool_)) else objective,
        force,
    )


def sample_rows(spec: DoESpec, start: int, stop: int) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``start..stop-1`` of the DoE: (sampled values (n, len(variables)), full design
    rows (n, len(names))). Row k is the same whichever chunk computes it.

    Parameters
    ----------
    spec : DoESpec
        The DoE.
    start, stop : int
        First row and one past the last.
    """
    n = stop - start
    d = len(spec.variables)
    if spec.method == "sobol":
        from scipy.stats import qmc

        engine = qmc.Sobol(d, scramble=True, seed=spec.seed)
        if start:
            engine.fast_forward(start)
        with warnings.catch_warnings():
            # Balance needs power-of-2 *totals*; a chunk of the sequence is a slice of it.
            warnings.filterwarnings("ignore", message="The balance properties of Sobol")
            unit = engine.random(n)
    else:
        # One independent stream per row block of 1024, so any chunking gives the same rows.
        blocks = []
        for block in range(start // 1024, (stop - 1) // 1024 + 1 if n else 0):
            rng = np.random.default_rng([spec.seed, block])
            values = rng.random((1024, d))
            lo, hi = max(start, block * 1024) - block * 1024, min(stop, (block + 1) * 1024) - block * 1024
            blocks.append(values[lo:hi])
        unit = np.concatenate(blocks) if blocks else np.empty((0, d))
    bounds = np.asarray(spec.bounds)
    sampled = bounds[:, 0] + unit * (bounds[:, 1] - bounds[:, 0])
    rows = np.tile(np.asarray(spec.base), (n, 1))
    for j, targets in enumerate(spec.targets):
        rows[:, list(targets)] = sampled[:, [j]]
    return sampled, rows


def evaluate_chunk(bounds: tuple, spec: DoESpec) -> dict:
    """One chunk of a DoE, rows ``bounds = (start, stop)``: its designs made and evaluated
    (a module-level function of plain inputs, for any executor).

    Parameters
    ----------
    bounds : (int, int)
        The chunk's rows (start, stop).
    spec : DoESpec
        The DoE.

    Returns
    -------
    dict
        ``design`` (n,) int64 row numbers, ``inputs`` (n, len(variables)), ``measures``
        (n, len(configurations), len(MEASURES)).
    """
    evaluate_rows, _ = _engine()
    start, stop = (int(b) for b in bounds)
    sampled, rows = sample_rows(spec, start, stop)
    measures = evaluate_rows(
        spec.names,
        rows,
        spec.configurations,
        spec.reading,
        spec.objective,
        None if spec.force_n is None else list(spec.force_n),
    )
    return {"design": np.arange(start, stop, dtype=np.int64), "inputs": sampled, "measures": measures}


#: The key of the plan in the Parquet schema's metadata.
METADATA_KEY = b"microscope_support.doe"


def _pyarrow():
    """pyarrow and pyarrow.parquet, or an error naming the extra that installs them."""
    pa = parallel.require("pyarrow", "cluster", "a design of experiments (run_doe, read_doe) writes Parquet and")
    pq = parallel.require(
        "pyarrow.parquet", "cluster", "a design of experiments (run_doe, read_doe) writes Parquet and"
    )
    return pa, pq


def _plan(spec: DoESpec, n_designs: int, chunk_size: int) -> dict:
    """What makes a DoE file: the sampling and evaluation, its size and chunking, the package
    version (JSON-ready, as stored)."""
    from microscope_support import __version__

    plan = spec.metadata()
    plan.update(
        {
            "design": dict(zip(spec.names, spec.base)),
            "n_designs": int(n_designs),
            "chunk_size": int(chunk_size),
            "version": __version__,
        }
    )
    return json.loads(json.dumps(plan))


def _schema(spec: DoESpec, measures: tuple, plan: dict):
    pa, _ = _pyarrow()

    fields = [pa.field("design", pa.int64())]
    fields += [pa.field(name, pa.float64()) for name in spec.variables]
    fields += [pa.field(f"{m}_config{c}", pa.float64()) for c in spec.configurations for m in measures]
    return pa.schema(fields, metadata={METADATA_KEY: json.dumps(plan).encode()})


def _table(chunk: dict, spec: DoESpec, schema, measures: tuple):
    pa, _ = _pyarrow()

    columns = [pa.array(chunk["design"])]
    columns += [pa.array(chunk["inputs"][:, j]) for j in range(len(spec.variables))]
    values = chunk["measures"]
    columns += [pa.array(values[:, k, i]) for k in range(len(spec.configurations)) for i in range(len(measures))]
    return pa.Table.from_arrays(columns, schema=schema)


@dataclass(frozen=True)
class DoEResult:
    """What :func:`run_doe` wrote: ``n_designs`` in ``path``, of which ``designs_computed``
    in this call (the others were kept from an interrupted run).

    Parameters
    ----------
    path : Path
        The Parquet file written.
    n_designs, n_chunks : int
        Designs in the file and chunks they were sent in.
    configurations : tuple of int
        Configurations evaluated.
    executor : str
        Where it ran (:func:`microscope_support.parallel.executor_name`).
    seconds : float
        Wall time [s].
    designs_computed : int
        Designs computed in this call (the rest were kept from an interrupted run).
    """

    path: Path
    n_designs: int
    n_chunks: int
    configurations: tuple
    executor: str
    seconds: float
    designs_computed: int | None = None

    @property
    def evaluations(self) -> int:
        """Designs x configurations."""
        return self.n_designs * len(self.configurations)

    @property
    def designs_resumed(self) -> int:
        """Designs kept from an earlier, interrupted run."""
        return self.n_designs - (self.n_designs if self.designs_computed is None else self.designs_computed)


class DoEResumeError(ValueError):
    """``resume=True`` found a DoE of another plan. ``differences``: (field, stored, asked)."""

    def __init__(self, message: str, differences: list):
        super().__init__(message)
        self.differences = differences


class DoEInterrupted(parallel.StudyInterrupted):
    """Ctrl-C during :func:`run_doe`: ``designs_saved`` of ``n_designs`` are in ``parts``
    (the folder of the unfinished run); ``run_doe(..., resume=True)`` continues."""

    def __init__(self, message: str, designs_saved: int, n_designs: int, parts: Path):
        super().__init__(message)
        self.designs_saved, self.n_designs, self.parts = designs_saved, n_designs, parts


class UnfinishedDoEWarning(UserWarning):
    """:func:`read_doe` read the parts of a DoE that has not finished."""


_PART = re.compile(r"rows-(\d{12})-(\d{12})\.parquet")


def parts_folder(path) -> Path:
    """The folder of the parts of an unfinished DoE whose file is ``path``.

    Parameters
    ----------
    path : str or Path
        The DoE's file.
    """
    path = Path(path)
    return path.with_name(path.name + ".parts")


def _part_path(parts: Path, start: int, stop: int) -> Path:
    return parts / f"rows-{start:012d}-{stop:012d}.parquet"


def _part_files(parts: Path) -> dict:
    """{(start, stop): path} of the complete parts (by name) in ``parts``, in row order."""
    found = {}
    if parts.is_dir():
        for file in parts.iterdir():
            match = _PART.fullmatch(file.name)
            if match:
                found[(int(match[1]), int(match[2]))] = file
    return dict(sorted(found.items()))


def _fsync_folder(folder: Path) -> None:
    try:
        descriptor = os.open(folder, os.O_RDONLY)
    except OSError:  # pragma: no cover - a platform without directory descriptors
        return
    try:
        os.fsync(descriptor)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(descriptor)


def _write_atomically(target: Path, write, suffix: str) -> None:
    """``write(file)`` into ``target`` + ``suffix``, flushed to disk, renamed to ``target``
    (so that ``target`` exists only complete)."""
    temporary = target.with_name(target.name + suffix)
    with open(temporary, "wb") as handle:
        write(handle)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, target)


def _remove_parts(parts: Path) -> None:
    """The parts folder of a DoE and its files (only the files a DoE writes)."""
    if not parts.is_dir():
        return
    for file in parts.iterdir():
        if _PART.fullmatch(file.name) or _PART.fullmatch(file.name.removesuffix(".tmp")):
            file.unlink(missing_ok=True)
    try:
        parts.rmdir()
    except OSError:
        warnings.warn(f"{parts} holds files that are not parts of a DoE: left in place", stacklevel=3)


def _stored_plan(schema_metadata, where) -> dict:
    metadata = schema_metadata or {}
    if METADATA_KEY not in metadata:
        raise ValueError(f"{where} is not a DoE file of microscope_support (no {METADATA_KEY.decode()!r} metadata)")
    return json.loads(metadata[METADATA_KEY])


def _differences(stored: dict, asked: dict) -> list:
    """(field, stored, asked) for every field of the plan that differs."""
    out = []
    for key, value in asked.items():
        old = stored.get(key, "(not stored)")
        if old == value:
            continue
        if key == "design" and isinstance(old, dict):
            changed = [n for n in value if old.get(n) != value[n]]
            shown = ", ".join(f"{n} stored {old.get(n)!r}, asked {value[n]!r}" for n in changed[:3])
            more = f" and {len(changed) - 3} more" if len(changed) > 3 else ""
            out.append((key, old, value, f"design values differ: {shown}{more}"))
        else:
            out.append((key, old, value, f"{key}: stored {old!r}, asked {value!r}"))
    return out


def _check_plan(stored: dict, asked: dict, where: Path) -> None:
    differences = _differences(stored, asked)
    if differences:
        raise DoEResumeError(
            f"cannot resume {where}: it holds another DoE ({'; '.join(d[3] for d in differences)}). Ask for the same "
            "DoE to continue it, or run without resume to replace it.",
            [d[:3] for d in differences],
        )


def _complete_parts(parts: Path, plan: dict, planned: set) -> dict:
    """The parts of an unfinished run that can be kept ({(start, stop): path}); the plan
    checked against the one asked; a ``.tmp`` (interrupted while written) or unreadable part
    deleted."""
    _, pq = _pyarrow()
    for file in parts.glob("*.tmp"):
        file.unlink(missing_ok=True)
    kept = {}
    for bounds, file in _part_files(parts).items():
        try:
            metadata = pq.read_metadata(file)
        except Exception:  # a part cut short (a file system without atomic renames): computed again
            file.unlink(missing_ok=True)
            continue
        _check_plan(_stored_plan(metadata.schema.to_arrow_schema().metadata, file), plan, parts)
        if bounds not in planned or metadata.num_rows != bounds[1] - bounds[0]:
            file.unlink(missing_ok=True)
            continue
        kept[bounds] = file
    return kept


def _saved_designs(parts: Path) -> int:
    return sum(stop - start for start, stop in _part_files(parts))


def _progress_bar(progress, n_designs: int, initial: int, name: str):
    if progress is None or progress == "auto":
        import sys

        show = bool(getattr(sys.stderr, "isatty", lambda: False)())
    elif isinstance(progress, (bool, np.bool_)):
        show = bool(progress)
    else:
        raise ValueError(f"progress = {progress!r} must be True, False or 'auto' (on when stderr is a terminal)")
    if not show:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        raise parallel.MissingExtraError(
            "the DoE's progress bar needs tqdm, part of the 'studies' extra: pip install 'microscope_support[studies]'"
        ) from None
    return tqdm(total=n_designs, initial=initial, unit="design", desc=name, smoothing=0.1, dynamic_ncols=True)


def run_doe(
    path,
    n_designs: int,
    design: Design | None = None,
    *,
    variables=None,
    configurations=(4,),
    method: str = "sobol",
    seed: int = 0,
    objective=False,
    force_n=None,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    n_jobs: int = 1,
    client=None,
    max_in_flight: int | None = None,
    compression: str = "zstd",
    resume: bool = False,
    progress="auto",
) -> DoEResult:
    """Run a DoE of ``n_designs`` designs and stream its results to the Parquet file ``path``.

    Parameters
    ----------
    path : str or Path
        The Parquet file written (replaced if it exists, unless ``resume``). Until the run
        finishes, the chunks done are in the folder ``<path>.parts`` (see the module
        docstring).
    n_designs : int
        Designs (rows); with ``method="sobol"`` a power of 2 keeps the sequence balanced.
    design, variables, configurations, method, seed, objective, force_n
        See :func:`doe_spec`.
    chunk_size : int
        Designs per task and per row group (hundreds to thousands: a task's scheduling
        costs milliseconds, a design in a configuration ~0.2 ms).
    n_jobs, client
        The executor (:func:`.parallel.map_chunks`): this process, joblib processes, or a
        ``dask.distributed.Client``.
    max_in_flight : int, optional
        Chunks pending at once (default twice the workers): the memory bound.
    compression : str
        Parquet compression codec.
    resume : bool
        Continue the unfinished run of the same DoE at ``path`` (computing only its missing
        chunks), or leave a finished ``path`` of the same DoE as it is; start from the
        beginning when there is nothing to resume. A DoE of another plan is refused
        (:class:`DoEResumeError`).
    progress : bool or "auto"
        A tqdm progress bar (designs done, rate, time left); "auto": when stderr is a
        terminal.

    Raises
    ------
    DoEResumeError
        ``resume=True`` and the file or its parts hold another DoE (the message names every
        field that differs, stored against asked).
    DoEInterrupted
        Ctrl-C: the message says how many designs are saved and how to resume.
    microscope_support.parallel.WorkersLostError
        A chunk killed every Dask worker that ran it (the designs done are saved: resume).
    microscope_support.parallel.MissingExtraError
        pyarrow is not installed (``pip install 'microscope_support[cluster]'``).
    """
    _, pq = _pyarrow()
    n_designs = parallel._check_int("n_designs", n_designs)
    chunk_size = parallel._check_int("chunk_size", chunk_size)
    if not isinstance(resume, (bool, np.bool_)):
        raise ValueError(f"resume = {resume!r} must be True or False")
    spec = doe_spec(
        design,
        variables=variables,
        configurations=configurations,
        method=method,
        seed=seed,
        objective=objective,
        force_n=force_n,
    )
    executor = parallel.executor_name(n_jobs, client)  # checks n_jobs and client
    _, measures = _engine()
    plan = _plan(spec, n_designs, chunk_size)
    schema = _schema(spec, measures, plan)
    slices = parallel.chunk_slices(n_designs, chunk_size)
    planned = [(s.start, s.stop) for s in slices]
    path = Path(path)
    parts = parts_folder(path)
    start = time.perf_counter()

    if resume and path.is_file():
        _check_plan(_stored_plan(pq.read_schema(path).metadata, path), plan, path)
        if pq.read_metadata(path).num_rows == n_designs:  # finished: nothing to do
            _remove_parts(parts)
            return DoEResult(
                path, n_designs, len(slices), spec.configurations, executor, time.perf_counter() - start, 0
            )
    if resume and parts.is_dir():
        kept = _complete_parts(parts, plan, set(planned))
    else:
        _remove_parts(parts)
        kept = {}
    path.unlink(missing_ok=True)
    parts.mkdir(parents=True, exist_ok=True)
    todo = [bounds for bounds in planned if bounds not in kept]
    bar = _progress_bar(progress, n_designs, n_designs - sum(b - a for a, b in todo), path.name)

    def write_part(bounds, table):
        # Parts are temporary: uncompressed, no dictionary (the values are all distinct), so
        # that writing and reading them back costs little against computing them.
        _write_atomically(
            _part_path(parts, *bounds),
            lambda handle: pq.write_table(
                table, handle, compression="none", use_dictionary=False, row_group_size=chunk_size
            ),
            ".tmp",
        )

    def saved_message() -> str:
        saved = _saved_designs(parts)
        return (
            f"{saved} of {n_designs} designs ({len(_part_files(parts))} of {len(planned)} chunks) are saved in "
            f"{parts}; resume with run_doe({str(path)!r}, {n_designs}, ..., resume=True) and the same arguments "
            f"(command line: microscope-support doe {path} --designs {n_designs} ... --resume)"
        )

    try:
        try:
            results = parallel.imap_chunks(
                evaluate_chunk, todo, args=(spec,), n_jobs=n_jobs, client=client, max_in_flight=max_in_flight
            )
            for bounds, chunk in zip(todo, results):
                write_part(bounds, _table(chunk, spec, schema, measures))
                del chunk
                if bar is not None:
                    bar.update(bounds[1] - bounds[0])

            # Every chunk is there: one file, the parts in row order as its row groups.
            def assemble(handle):
                with pq.ParquetWriter(handle, schema, compression=compression, use_dictionary=False) as writer:
                    for bounds in planned:
                        writer.write_table(pq.ParquetFile(_part_path(parts, *bounds)).read(), row_group_size=chunk_size)

            _write_atomically(path, assemble, ".partial")
            _fsync_folder(path.parent)
        finally:
            if bar is not None:
                bar.close()
    except KeyboardInterrupt:
        saved = _saved_designs(parts)
        raise DoEInterrupted(f"DoE interrupted (Ctrl-C): {saved_message()}", saved, n_designs, parts) from None
    except parallel.WorkersLostError as error:
        raise parallel.WorkersLostError(
            f"{error} The DoE stopped: {saved_message()}.",
            error.task,
            error.allowed_failures,
            error.chunks_done,
            error.chunks_total,
        ) from error
    _remove_parts(parts)
    return DoEResult(
        path,
        n_designs,
        len(slices),
        spec.configurations,
        executor,
        time.perf_counter() - start,
        sum(b - a for a, b in todo),
    )


def _read_parts(path: Path, columns=None):
    """The table of the complete parts of an unfinished DoE (with a warning), or None."""
    pa, pq = _pyarrow()
    parts = parts_folder(path)
    files = _part_files(parts)
    if not parts.is_dir():
        return None
    warnings.warn(
        f"{path} is not finished: reading the {sum(b - a for a, b in files)} designs saved in {parts} "
        "(continue the run with run_doe(..., resume=True))",
        UnfinishedDoEWarning,
        stacklevel=3,
    )
    tables = []
    for file in files.values():
        try:
            tables.append(pq.read_table(file, columns=columns))
        except Exception:  # pragma: no cover - a part cut short: resume computes it again
            continue
    if not tables:
        return None
    return pa.concat_tables(tables)


def read_doe(path, columns=None):
    """A DoE file as a pandas DataFrame (only ``columns`` if given).

    For a run that has not finished (no ``path``, its ``<path>.parts`` folder there) the
    designs saved so far, with an :class:`UnfinishedDoEWarning`.

    Parameters
    ----------
    path : str or Path
        A file written by :func:`run_doe` (or the path of an unfinished run).
    columns : sequence of str, optional
        Columns to read (default all).
    """
    _, pq = _pyarrow()
    path = Path(path)
    if path.is_file():
        return pq.read_table(path, columns=columns).to_pandas()
    table = _read_parts(path, columns)
    if table is None:
        raise FileNotFoundError(f"{path}: no such DoE file (nor the parts of an unfinished run)")
    return table.to_pandas()


def read_doe_metadata(path) -> dict:
    """The plan stored in a DoE file (method, seed, variables, bounds, configurations,
    reading, objective, force_n, design, n_designs, chunk_size, version), or in the parts of
    an unfinished run.

    Parameters
    ----------
    path : str or Path
        A file written by :func:`run_doe` (or the path of an unfinished run).
    """
    _, pq = _pyarrow()
    path = Path(path)
    if path.is_file():
        return _stored_plan(pq.read_schema(path).metadata, path)
    files = _part_files(parts_folder(path))
    if not files:
        raise FileNotFoundError(f"{path}: no such DoE file (nor the parts of an unfinished run)")
    return _stored_plan(pq.read_schema(next(iter(files.values()))).metadata, path)


def predicted_doe_seconds(
    n_designs: int,
    n_configurations: int,
    seconds_per_evaluation: float,
    workers: int = 1,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    task_overhead_s: float = 0.0,
) -> float:
    """Wall time [s] of a DoE predicted from the engine's cost per design and configuration.

    Parameters
    ----------
    n_designs : int
        Designs of the DoE.
    n_configurations : int
        Configurations each design is evaluated in.
    seconds_per_evaluation : float
        Measured cost of one design in one configuration on one core [s].
    workers : int
        Worker processes.
    chunk_size : int
        Designs per task.
    task_overhead_s : float
        Scheduling cost per task [s].
    """
    n_tasks = math.ceil(n_designs / chunk_size)
    return parallel.predicted_seconds(
        n_designs * n_configurations, seconds_per_evaluation, workers, n_tasks, task_overhead_s
    )
