"""Studies that survive faults (issue 19): a lost Dask worker, a chunk that kills every worker.

A real ``LocalCluster`` per test: two worker processes (each under a nanny, which starts a
new worker when one dies) on 127.0.0.1, one thread each. In every study that takes ``client=`` one
worker kills its own process with SIGKILL when it starts its second chunk
(tests/fault_injection.py); the study must finish with the serial run's numbers, bit for
bit (``DataFrame.equals`` / ``np.array_equal``, NaN where NaN), and the kill must have
happened (the killed pid is gone, a new worker took its place).

A chunk that kills every worker it lands on is given up after
``distributed.scheduler.allowed-failures`` (1 on the cluster of that test) and the package's
``WorkersLostError`` says so; a DoE stopped that way keeps the designs it had saved and
resumes to the serial run's file.
"""

import os
import threading
import time

import numpy as np
import pandas as pd
import pytest

distributed = pytest.importorskip("dask.distributed", reason="the fault tests need dask[distributed]")
pytest.importorskip("pyarrow", reason="the DoE needs pyarrow")

import dask  # noqa: E402

from microscope_support.damper import robust  # noqa: E402
from microscope_support import parallel  # noqa: E402
from microscope_support.studies import doe, sensitivity, sweeps  # noqa: E402
from microscope_support.studies.optimisation import minimise_settling_time  # noqa: E402
from tests.fault_injection import KillOneWorker, PoisonChunk, killed_pid  # noqa: E402

CLUSTER = dict(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1")


@pytest.fixture
def lose_a_worker(tmp_path):
    """A client of a fresh two-worker cluster in which one worker will be killed; checks after
    the test that it was (a cluster per test: the nanny's replacement worker can take a while
    to come up on a loaded machine, and the next test must not depend on it)."""
    marker = tmp_path / "killed"
    with distributed.LocalCluster(**CLUSTER) as cluster, distributed.Client(cluster) as client:
        client.wait_for_workers(2, timeout=120)
        client.register_plugin(KillOneWorker(marker, after=2), name="kill-one")
        yield client
    pid = killed_pid(marker)
    assert pid is not None, "no worker was killed: the test would prove nothing"
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def _identical(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


def test_sweep_survives_a_lost_worker(lose_a_worker):
    kwargs = dict(variables=None, levels=3, configurations=(1, 4), objective=False, progress=False)
    serial = sweeps.one_at_a_time(**kwargs)  # 132 designs: 3 chunks of 64
    on_dask = sweeps.one_at_a_time(client=lose_a_worker, **kwargs)
    assert len(serial) == 44 * 3 * 2
    assert serial.equals(on_dask)


def test_redistribution_survives_a_lost_worker(lose_a_worker):
    offsets = np.linspace(-0.2, 0.2, 12)  # 144 cells: 3 chunks
    kwargs = dict(configurations=(4,), row_offsets=offsets, column_offsets=offsets, objective=False, progress=False)
    serial = sweeps.redistribution_study("horizontal", **kwargs)
    on_dask = sweeps.redistribution_study("horizontal", client=lose_a_worker, **kwargs)
    assert len(serial) == 144 and serial["settling_time_s"].notna().all()
    assert serial.equals(on_dask)


def test_sobol_analysis_survives_a_lost_worker(lose_a_worker):
    kwargs = dict(configurations=(1, 4), objective_configuration=4, num_resamples=50, progress=False)
    serial = sensitivity.model_sensitivity(16, 1, **kwargs)  # 736 designs: 3 chunks of 256
    on_dask = sensitivity.model_sensitivity(16, 1, client=lose_a_worker, **kwargs)
    assert serial["n_designs"] == on_dask["n_designs"] == 16 * 46
    for key in ("outputs", "mean_settling_time_s", "objective_s_mm"):
        assert serial[key].equals(on_dask[key]), key
    assert serial["mean_settling_time_s"]["ST"].notna().all()


def test_optimisation_survives_a_lost_worker(lose_a_worker):
    kwargs = dict(
        configurations=[4],
        method="differential_evolution",
        de_population=4,
        de_max_generations=3,
        max_iterations=3,
        chunk_size=16,
    )
    serial = minimise_settling_time(**kwargs)
    on_dask = minimise_settling_time(client=lose_a_worker, **kwargs)
    assert serial.n_evaluations == on_dask.n_evaluations > 16
    assert serial.mean_settling_time_s == on_dask.mean_settling_time_s
    pd.testing.assert_frame_equal(serial.variables, on_dask.variables, check_exact=True)


def test_robust_damper_survives_a_lost_worker(lose_a_worker, monkeypatch):
    # Chunks of 3 tunings (the default is one chunk per worker: 2 here), so that the kill
    # at a worker's second chunk comes part-way through the grid.
    split_rows = parallel.split_rows
    monkeypatch.setattr(parallel, "split_rows", lambda values, chunk_size=3: split_rows(values, 3))
    kwargs = dict(configurations=[1, 4], microscope_masses_kg=[9.0, 12.0], grid_size=(4, 3), max_evaluations=30)
    serial = robust.robust_damper(0.1, **kwargs)
    on_dask = robust.robust_damper(0.1, client=lose_a_worker, **kwargs)
    assert serial.evaluations == on_dask.evaluations
    assert (serial.damper, serial.worst_case_s, serial.case_settling_times_s) == (
        on_dask.damper,
        on_dask.worst_case_s,
        on_dask.case_settling_times_s,
    )
    assert _identical(serial.grid["worst_case_s"], on_dask.grid["worst_case_s"])


def test_doe_survives_a_lost_worker(lose_a_worker, tmp_path):
    kwargs = dict(configurations=(1, 4), chunk_size=128, seed=7)
    serial = doe.run_doe(tmp_path / "serial.parquet", 1000, **kwargs)  # 8 chunks
    on_dask = doe.run_doe(tmp_path / "dask.parquet", 1000, client=lose_a_worker, max_in_flight=3, **kwargs)
    a, b = doe.read_doe(serial.path), doe.read_doe(on_dask.path)
    assert len(a) == 1000 and list(a["design"]) == list(range(1000))
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert doe.read_doe_metadata(serial.path) == doe.read_doe_metadata(on_dask.path)


# ------------------------------------------------------------------ a task that kills every worker


@pytest.fixture
def fragile_client():
    """A cluster that gives a task up after 1 lost worker (the default is 3)."""
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 1}),
        distributed.LocalCluster(**CLUSTER) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield client


def test_a_chunk_that_kills_every_worker_raises_the_package_error(fragile_client, tmp_path):
    """A DoE (16 chunks) whose fourth-or-later chunk kills every worker that starts it: after 2 lost
    workers (allowed-failures = 1) the study stops with WorkersLostError, which names the
    setting and says what to do; the designs saved before stay and a resume (serial here)
    ends with the uninterrupted run's file."""
    arm, claim = tmp_path / "arm", tmp_path / "claim"
    fragile_client.register_plugin(PoisonChunk(arm, claim), name="poison")
    path = tmp_path / "doe.parquet"
    parts = doe.parts_folder(path)
    kwargs = dict(configurations=(4,), chunk_size=64, seed=3)

    def arm_after_three_parts():
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and len(list(parts.glob("*.parquet"))) < 3:
            time.sleep(0.002)
        arm.touch()

    watcher = threading.Thread(target=arm_after_three_parts, daemon=True)
    watcher.start()
    try:
        with pytest.raises(parallel.WorkersLostError) as caught:
            doe.run_doe(path, 1000, client=fragile_client, max_in_flight=2, **kwargs)
    finally:
        watcher.join()
    message = str(caught.value)
    assert "distributed.scheduler.allowed-failures = 1" in message and "2 workers died" in message
    assert "chunk_size" in message and "resume=True" in message
    assert caught.value.task == claim.read_text()
    saved = doe.read_doe_metadata(path)  # the parts of the unfinished run
    assert saved["n_designs"] == 1000 and not path.exists()
    with pytest.warns(doe.UnfinishedDoEWarning):
        kept = doe.read_doe(path)
    assert 3 * 64 <= len(kept) < 1000 and f"{len(kept)} of 1000 designs" in message

    resumed = doe.run_doe(path, 1000, resume=True, **kwargs)
    assert resumed.designs_computed == 1000 - len(kept)
    fresh = doe.run_doe(tmp_path / "fresh.parquet", 1000, **kwargs)
    pd.testing.assert_frame_equal(doe.read_doe(path), doe.read_doe(fresh.path), check_exact=True)


def _kill_own_worker(chunk):
    os.kill(os.getpid(), 9)


def test_map_chunks_on_a_worker_killing_task(fragile_client):
    with pytest.raises(parallel.WorkersLostError, match="allowed-failures") as caught:
        parallel.map_chunks(_kill_own_worker, [1, 2], client=fragile_client)
    assert caught.value.allowed_failures == 1 and caught.value.chunks_total == 2
