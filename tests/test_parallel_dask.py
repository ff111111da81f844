"""Studies on a Dask cluster (parallel.py, studies/doe.py; issue 12).

A real ``dask.distributed.LocalCluster``: two worker processes on 127.0.0.1, one thread
each, no dashboard. The studies' chunks run serially, on the cluster (``client=``) and on
joblib's Dask backend; the results must be identical bit for bit (``np.array_equal``, NaN
where a measure is not defined counting as equal) -- for a one-at-a-time sweep, a Sobol
analysis (the sampled outputs and the indices) and the robust damper's case grid.

The streaming DoE's memory: in a subprocess (a client of the same cluster), the peak of
Python-traced memory (tracemalloc: numpy's buffers included) of a DoE of 10^5 designs in
one configuration must stay within 25 % (+2 MB) of the peak of 10^4 designs, while holding
the 10^5 results at once would add more than 30 MB.
"""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pandas as pd
import pytest

distributed = pytest.importorskip("dask.distributed", reason="the Dask tests need dask[distributed]")
pytest.importorskip("pyarrow", reason="the streaming DoE needs pyarrow")

from microscope_support import load_design  # noqa: E402
from microscope_support import parallel  # noqa: E402
from microscope_support.studies import doe  # noqa: E402
from microscope_support.studies import sensitivity, sweeps  # noqa: E402
from microscope_support.damper import robust  # noqa: E402

try:  # the batch engine moved from studies.sweeps to dynamics.engine (issue 8 refactor)
    from microscope_support.dynamics.engine import MEASURES, evaluate_rows
except ImportError:  # pragma: no cover
    from microscope_support.studies.sweeps import MEASURES, evaluate_rows

SIX = (1, 2, 3, 4, 5, 6)


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1"
    )
    client = distributed.Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def _chunked_rows(names, values, configurations, reading, objective, chunk_size, **executor):
    chunks = parallel.split_rows(values, chunk_size)
    results = parallel.map_chunks(
        evaluate_rows, chunks, args=(names, configurations, reading, objective), chunk_argument=1, **executor
    )
    return parallel.concatenate(results, empty_shape=(0, len(configurations), len(MEASURES)))


def _identical(a, b):
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


def test_the_cluster_is_two_local_processes(client):
    workers = client.scheduler_info()["workers"]
    assert len(workers) == 2
    assert all(address.startswith("tcp://127.0.0.1:") for address in workers)
    assert len({info["pid"] if "pid" in info else address for address, info in workers.items()}) == 2
    assert parallel.n_workers(client=client) == 2
    assert parallel.executor_name(client=client) == "dask"


def test_sweep_identical_on_dask(client):
    import joblib

    labels, table = sweeps.one_at_a_time_table(levels=3)  # 44 variables x 3 levels
    names, values = tuple(table.columns), table.to_numpy()
    configurations = (1, 4)
    serial = _chunked_rows(names, values, configurations, "literal", (4,), 32)
    on_dask = _chunked_rows(names, values, configurations, "literal", (4,), 32, client=client)
    with joblib.parallel_config(backend="dask"):
        assert parallel.executor_name() == "joblib-dask"
        via_joblib = _chunked_rows(names, values, configurations, "literal", (4,), 32)
    assert serial.shape == (44 * 3, 2, len(MEASURES))
    assert np.isfinite(serial[:, 1, 0]).all() and np.isnan(serial[:, 0, 0]).all()  # S only in 4
    assert _identical(serial, on_dask)
    assert _identical(serial, via_joblib)
    # the chunks are the whole table's rows: the same numbers as one unchunked call
    assert _identical(serial, evaluate_rows(names, values, configurations, "literal", (4,)))


def test_sobol_analysis_identical_on_dask(client):
    design = load_design()
    problem = sensitivity.model_problem(design)
    x = sensitivity.sobol_sample(problem, 8, seed=3)
    table = sensitivity.sample_parameter_table(problem, x, design)
    names, values = tuple(table.columns), table.to_numpy()
    outputs = {}
    for name, executor in (("serial", {}), ("dask", {"client": client})):
        measures = _chunked_rows(names, values, SIX, design.reading, (4,), 96, **executor)
        mean_settling = measures[:, :, 1].mean(axis=1)
        s4 = measures[:, SIX.index(4), 0]
        outputs[name] = (
            measures,
            sensitivity.sobol_analyse(problem, mean_settling, seed=3),
            sensitivity.sobol_analyse(problem, s4, seed=3),
        )
    assert values.shape[0] == 8 * (len(problem["names"]) + 2)
    assert _identical(outputs["serial"][0], outputs["dask"][0])
    for k in (1, 2):
        pd.testing.assert_frame_equal(outputs["serial"][k], outputs["dask"][k], check_exact=True)
        assert outputs["serial"][k]["ST"].notna().all()


def test_robust_damper_case_grid_identical_on_dask(client):
    design = load_design()
    cases = robust.case_grid()
    tunings = [(f2, z2) for f2 in np.linspace(*robust.F2_BOUNDS_HZ, 3) for z2 in np.linspace(*robust.ZETA2_BOUNDS, 3)]
    serial = robust.evaluate_case_grid(design, 3.0, tunings, cases)
    chunks = [cases[i : i + 6] for i in range(0, len(cases), 6)]
    parts = parallel.map_chunks(
        robust.evaluate_case_grid, chunks, args=(design, 3.0, tunings), chunk_argument=3, client=client
    )
    on_dask = np.concatenate(parts, axis=1)
    assert serial.shape == (len(tunings), len(cases)) and len(cases) == 18
    assert np.isfinite(serial).all()
    assert _identical(serial, on_dask)


def test_robust_damper_on_dask_is_the_serial_design(client):
    """The user-facing call: robust_damper(..., client=) gives the serial result bit for bit
    (its initial grid of tunings x cases runs on the cluster)."""
    kwargs = dict(configurations=[1, 4], microscope_masses_kg=[9.0, 12.0], grid_size=(4, 3), max_evaluations=30)
    serial = robust.robust_damper(0.1, **kwargs)
    on_dask = robust.robust_damper(0.1, client=client, **kwargs)
    assert serial.evaluations == on_dask.evaluations > 4 * 3
    assert (serial.damper, serial.worst_case_s, serial.case_settling_times_s) == (
        on_dask.damper,
        on_dask.worst_case_s,
        on_dask.case_settling_times_s,
    )
    assert _identical(np.asarray(serial.grid["worst_case_s"]), np.asarray(on_dask.grid["worst_case_s"]))
    assert np.isfinite(serial.worst_case_s) and serial.worst_case_s > 0


def test_optimisation_populations_on_dask_are_the_serial_ones(client):
    """Differential evolution's populations (vectorised batches) evaluated on the cluster in
    chunks of 16 designs: the same optimum, objective and evaluation count as serially."""
    from microscope_support.studies.optimisation import minimise_settling_time

    kwargs = dict(
        configurations=[4],
        method="differential_evolution",
        de_population=4,
        de_max_generations=3,
        max_iterations=3,
        chunk_size=16,
    )
    serial = minimise_settling_time(**kwargs)
    on_dask = minimise_settling_time(client=client, **kwargs)
    assert serial.n_evaluations == on_dask.n_evaluations > 16
    assert serial.mean_settling_time_s == on_dask.mean_settling_time_s
    assert serial.mean_settling_time_s < serial.initial_mean_settling_time_s
    pd.testing.assert_frame_equal(serial.variables, on_dask.variables, check_exact=True)


def test_streaming_doe_identical_on_dask(client, tmp_path):
    serial = doe.run_doe(tmp_path / "serial.parquet", 1500, configurations=(1, 4), chunk_size=256, seed=7)
    on_dask = doe.run_doe(
        tmp_path / "dask.parquet", 1500, configurations=(1, 4), chunk_size=256, seed=7, client=client, max_in_flight=3
    )
    other_chunks = doe.run_doe(tmp_path / "chunks.parquet", 1500, configurations=(1, 4), chunk_size=1000, seed=7)
    a, b, c = (doe.read_doe(r.path) for r in (serial, on_dask, other_chunks))
    assert serial.executor == "serial" and on_dask.executor == "dask" and on_dask.n_chunks == 6
    assert len(a) == 1500 and list(a["design"]) == list(range(1500))
    assert a.columns[-1] == "static_deflection_mm_config4"
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    pd.testing.assert_frame_equal(a, c, check_exact=True)
    meta = doe.read_doe_metadata(serial.path)
    assert meta["method"] == "sobol" and meta["seed"] == 7 and meta["configurations"] == [1, 4]
    # every sampled value inside its study range
    for name, (lo, hi) in zip(meta["variables"], meta["bounds"]):
        assert a[name].between(lo, hi).all()


def test_map_chunks_checks_its_input():
    with pytest.raises(ValueError, match="n_jobs"):
        parallel.map_chunks(len, [[1]], n_jobs=0)
    with pytest.raises(TypeError, match="client must be a dask.distributed.Client"):
        parallel.map_chunks(len, [[1]], client="tcp://127.0.0.1:8786")
    with pytest.raises(ValueError, match="chunk_size"):
        parallel.chunk_slices(10, 0)
    with pytest.raises(ValueError, match="method"):
        doe.doe_spec(method="latin")
    with pytest.raises(ValueError, match="chunk_argument"):
        parallel.map_chunks(len, [[1]], chunk_argument=1)
    assert parallel.map_chunks(len, [[1, 2], [3]]) == [2, 1]
    assert parallel.map_chunks(divmod, [7, 9], args=(100,), chunk_argument=1) == [(14, 2), (11, 1)]


def test_joblib_processes_keep_chunk_order():
    assert parallel.executor_name(n_jobs=2) == "joblib"
    chunks = list(range(1, 9))
    assert parallel.map_chunks(divmod, chunks, args=(100,), chunk_argument=1, n_jobs=2) == [
        divmod(100, c) for c in chunks
    ]
    streamed = parallel.imap_chunks(divmod, iter(chunks), args=(100,), chunk_argument=1, n_jobs=2, max_in_flight=2)
    assert list(streamed) == [divmod(100, c) for c in chunks]
    assert [(s.start, s.stop) for s in parallel.chunk_slices(5, 2)] == [(0, 2), (2, 4), (4, 5)]


_MEMORY_SCRIPT = textwrap.dedent("""
    import json, sys, tracemalloc
    from dask.distributed import Client
    from microscope_support.studies import doe

    client = Client(sys.argv[1])
    folder = sys.argv[2]
    doe.run_doe(folder + "/warm.parquet", 256, chunk_size=256, client=client)   # imports, first tasks
    peaks = {}
    tracemalloc.start()
    for n in (10_000, 100_000):
        tracemalloc.reset_peak()
        result = doe.run_doe(f"{folder}/doe_{n}.parquet", n, chunk_size=2000, client=client, max_in_flight=4)
        peaks[n] = tracemalloc.get_traced_memory()[1]
    print(json.dumps({"peaks": peaks, "rows": doe.read_doe(result.path, columns=["design"]).shape[0],
                      "row_bytes": 8 * len(doe.read_doe(result.path).columns)}))
""")


def test_doe_memory_does_not_grow_with_its_size(client, tmp_path):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    run = subprocess.run(
        [sys.executable, "-c", _MEMORY_SCRIPT, client.scheduler.address, str(tmp_path)],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    report = json.loads(run.stdout.strip().splitlines()[-1])
    small, large = report["peaks"]["10000"], report["peaks"]["100000"]
    assert report["rows"] == 100_000
    held = 100_000 * report["row_bytes"]  # what holding the results in memory would take
    assert held > 30e6
    assert large <= 1.25 * small + 2e6, (small, large)
