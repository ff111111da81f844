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
  and configuration; the sampling (method, seed, ranges, reading, configurations) is stored
  in the file's metadata (:func:`read_doe_metadata`).

The engine's cost is about 0.2 ms per design and configuration without S (eq. 2.1.2), about
four times more with it (``objective``).
"""
from __future__ import annotations

import json
import math
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from microscope_support.design import Design, load_design, variable_names
from microscope_support.model.matrices import check_configurations
from microscope_support import parallel

__all__ = ["SAMPLING_METHODS", "DoESpec", "doe_spec", "sample_rows", "evaluate_chunk", "run_doe",
           "DoEResult", "read_doe", "read_doe_metadata"]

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
        return {"method": self.method, "seed": self.seed, "variables": list(self.variables),
                "bounds": [list(b) for b in self.bounds], "configurations": list(self.configurations),
                "reading": self.reading,
                "objective": self.objective if isinstance(self.objective, bool) else sorted(self.objective),
                "force_n": None if self.force_n is None else list(self.force_n)}


def doe_spec(design: Design | None = None, *, variables=None, configurations=(4,), method: str = "sobol",
             seed: int = 0, objective=False, force_n=None) -> DoESpec:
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
    return DoESpec(names, tuple(float(design[n]) for n in names), tuple(chosen), bounds, targets, method,
                   int(seed), configurations, design.reading, bool(objective) if isinstance(objective, (bool, np.bool_))
                   else objective, force)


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
    measures = evaluate_rows(spec.names, rows, spec.configurations, spec.reading, spec.objective,
                             None if spec.force_n is None else list(spec.force_n))
    return {"design": np.arange(start, stop, dtype=np.int64), "inputs": sampled, "measures": measures}


def _schema(spec: DoESpec, measures: tuple):
    import pyarrow as pa

    fields = [pa.field("design", pa.int64())]
    fields += [pa.field(name, pa.float64()) for name in spec.variables]
    fields += [pa.field(f"{m}_config{c}", pa.float64()) for c in spec.configurations for m in measures]
    metadata = {b"microscope_support.doe": json.dumps(spec.metadata()).encode()}
    return pa.schema(fields, metadata=metadata)


def _table(chunk: dict, spec: DoESpec, schema, measures: tuple):
    import pyarrow as pa

    columns = [pa.array(chunk["design"])]
    columns += [pa.array(chunk["inputs"][:, j]) for j in range(len(spec.variables))]
    values = chunk["measures"]
    columns += [pa.array(values[:, k, i]) for k in range(len(spec.configurations)) for i in range(len(measures))]
    return pa.Table.from_arrays(columns, schema=schema)


@dataclass(frozen=True)
class DoEResult:
    """What :func:`run_doe` wrote.

    Parameters
    ----------
    path : Path
        The Parquet file written.
    n_designs, n_chunks : int
        Designs evaluated and chunks they were sent in.
    configurations : tuple of int
        Configurations evaluated.
    executor : str
        Where it ran (:func:`microscope_support.parallel.executor_name`).
    seconds : float
        Wall time [s].
    """

    path: Path
    n_designs: int
    n_chunks: int
    configurations: tuple
    executor: str
    seconds: float

    @property
    def evaluations(self) -> int:
        """Designs x configurations."""
        return self.n_designs * len(self.configurations)


def run_doe(path, n_designs: int, design: Design | None = None, *, variables=None, configurations=(4,),
            method: str = "sobol", seed: int = 0, objective=False, force_n=None,
            chunk_size: int = DEFAULT_CHUNK_SIZE, n_jobs: int = 1, client=None,
            max_in_flight: int | None = None, compression: str = "zstd") -> DoEResult:
    """Run a DoE of ``n_designs`` designs and stream its results to the Parquet file ``path``.

    Parameters
    ----------
    path : str or Path
        The Parquet file written (replaced if it exists).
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
    """
    import pyarrow.parquet as pq

    n_designs = parallel._check_int("n_designs", n_designs)
    chunk_size = parallel._check_int("chunk_size", chunk_size)
    spec = doe_spec(design, variables=variables, configurations=configurations, method=method, seed=seed,
                    objective=objective, force_n=force_n)
    _, measures = _engine()
    schema = _schema(spec, measures)
    slices = parallel.chunk_slices(n_designs, chunk_size)
    bounds = ((s.start, s.stop) for s in slices)
    path = Path(path)
    start = time.perf_counter()
    executor = parallel.executor_name(n_jobs, client)
    temporary = path.with_name(path.name + ".partial")
    with pq.ParquetWriter(temporary, schema, compression=compression) as writer:
        for chunk in parallel.imap_chunks(evaluate_chunk, bounds, args=(spec,), n_jobs=n_jobs, client=client,
                                          max_in_flight=max_in_flight):
            writer.write_table(_table(chunk, spec, schema, measures), row_group_size=chunk_size)
            del chunk
    temporary.replace(path)
    return DoEResult(path, n_designs, len(slices), spec.configurations, executor, time.perf_counter() - start)


def read_doe(path, columns=None):
    """A DoE file as a pandas DataFrame (only ``columns`` if given).

    Parameters
    ----------
    path : str or Path
        A file written by :func:`run_doe`.
    columns : sequence of str, optional
        Columns to read (default all).
    """
    import pyarrow.parquet as pq

    return pq.read_table(path, columns=columns).to_pandas()


def read_doe_metadata(path) -> dict:
    """The sampling plan stored in a DoE file (method, seed, variables, bounds, ...).

    Parameters
    ----------
    path : str or Path
        A file written by :func:`run_doe`.
    """
    import pyarrow.parquet as pq

    metadata = pq.read_schema(path).metadata or {}
    key = b"microscope_support.doe"
    if key not in metadata:
        raise ValueError(f"{path} is not a DoE file of microscope_support (no {key.decode()!r} metadata)")
    return json.loads(metadata[key])


def predicted_doe_seconds(n_designs: int, n_configurations: int, seconds_per_evaluation: float,
                          workers: int = 1, chunk_size: int = DEFAULT_CHUNK_SIZE,
                          task_overhead_s: float = 0.0) -> float:
    """Wall time of a DoE predicted from the engine's cost per design and configuration."""
    n_tasks = math.ceil(n_designs / chunk_size)
    return parallel.predicted_seconds(n_designs * n_configurations, seconds_per_evaluation, workers,
                                      n_tasks, task_overhead_s)
