"""A Sobol analysis of the stand on a Dask cluster (README, "Large studies on a cluster").

    python examples/sobol_on_a_cluster.py [N] [SCHEDULER]

N (a power of 2, default 16384 = 2^14) base samples: N x 46 designs, each in the six
configurations of Table 2.1. SCHEDULER is the address of a running Dask scheduler
("tcp://host:8786"); without it a LocalCluster of two worker processes is started on this
machine. The result is the same, bit for bit, on any cluster (and serially).
"""
import sys
import time

from dask.distributed import Client, LocalCluster

from microscope_support.studies.sensitivity import model_sensitivity


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 2 ** 14
    if len(sys.argv) > 2:
        client = Client(sys.argv[2])                          # an existing scheduler
    else:
        client = Client(LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=":0"))
    start = time.perf_counter()
    indices = model_sensitivity(n, client=client, progress=False)
    seconds = time.perf_counter() - start
    print(f"N = {n}: {indices['n_designs']:,} designs x 6 configurations in {seconds:.0f} s "
          f"on {len(client.scheduler_info()['workers'])} workers")
    print(indices["mean_settling_time_s"].head(8)[["group", "S1", "ST", "ST_conf"]].to_string())
    client.close()


if __name__ == "__main__":
    main()
