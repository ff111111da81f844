"""The studies take a Dask client and nothing else changes: a one-at-a-time sweep and a Sobol
analysis on a real LocalCluster (two worker processes on the loopback interface) equal the
serial run exactly (``DataFrame.equals``: same values bit for bit, NaN where NaN)."""

import pytest

pytest.importorskip("dask.distributed")
from dask.distributed import Client, LocalCluster  # noqa: E402

from microscope_support.studies import sensitivity, sweeps  # noqa: E402


@pytest.fixture(scope="module")
def client():
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1"
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def test_a_sweep_with_a_client_equals_the_serial_sweep(client):
    serial = sweeps.one_at_a_time(["TAy", "M3"], 3, (1, 4), objective=False, progress=False)
    on_dask = sweeps.one_at_a_time(["TAy", "M3"], 3, (1, 4), objective=False, progress=False, client=client)
    assert serial.equals(on_dask)


def test_a_sobol_analysis_with_a_client_equals_the_serial_one(client):
    serial = sensitivity.model_sensitivity(16, 1, progress=False)
    on_dask = sensitivity.model_sensitivity(16, 1, progress=False, client=client)
    frames = [k for k in serial if hasattr(serial[k], "equals")]
    assert frames
    for key in frames:
        assert serial[key].equals(on_dask[key]), key
