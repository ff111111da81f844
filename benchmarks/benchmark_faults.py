"""A DoE that survives faults (issue 19): a worker killed at mid-run, a run interrupted and resumed.

Usage::

    nice .venv/bin/python -m benchmarks.benchmark_faults [--designs 100000] [--configurations 4]
        [--chunk-size 2048]

On a Dask ``LocalCluster`` of 2 worker processes (one thread each, loopback), a Sobol DoE of
``--designs`` designs (default 10^5) in ``--configurations`` (default configuration 4 only,
to keep the run short; no S) streamed to Parquet (:func:`microscope_support.studies.doe.run_doe`):

1. undisturbed: the fresh run, the reference -- once before the faults and once after them,
   the mean of the two being the fresh run's time (the machine's load drifts);
2. one worker killed (SIGKILL from this process, as an out-of-memory killer would) once half
   of the chunks are saved; the nanny starts a new worker; the extra wall time against 1,
   and the file compared with 1's (row for row, bit for bit);
3. the same DoE interrupted by Ctrl-C (SIGINT to the main thread) once half of the chunks
   are saved -- how long the stop took and how many designs it kept -- then resumed
   (``resume=True``): the resume's wall time against the fresh run's (goal: at most 55 % at
   a 50 % interruption) and its file compared with 1's.

The machine's 2 cores are shared with other jobs: the load average is printed beside the times.
"""
from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_variable] = "1"

import argparse  # noqa: E402
import signal  # noqa: E402
import tempfile  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402


def _load() -> str:
    return f"{os.getloadavg()[0]:.1f}"


def _when_half_saved(parts, n_chunks: int, action, report: dict) -> threading.Thread:
    """A thread that runs ``action()`` once half of the DoE's chunks are saved in ``parts``."""

    def watch():
        while len(list(parts.glob("*.parquet"))) < (n_chunks + 1) // 2:
            if report.get("stop"):
                return
            time.sleep(0.005)
        report["at"] = time.perf_counter()
        report["saved_chunks"] = len(list(parts.glob("*.parquet")))
        action()

    thread = threading.Thread(target=watch, daemon=True)
    thread.start()
    return thread


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=100_000)
    parser.add_argument("--configurations", default="4", help="comma-separated Table 2.1 numbers (default 4)")
    parser.add_argument("--chunk-size", type=int, default=2048)
    args = parser.parse_args()
    configurations = tuple(int(c) for c in args.configurations.split(","))

    import pandas as pd
    from dask.distributed import Client, LocalCluster

    from microscope_support.studies import doe, parallel

    n, chunk = args.designs, args.chunk_size
    n_chunks = len(parallel.chunk_slices(n, chunk))
    kwargs = dict(configurations=configurations, chunk_size=chunk, seed=0, progress=False)
    print(f"load average at start: {_load()} (2 cores, shared)", flush=True)
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                           host="127.0.0.1")
    client = Client(cluster)
    rows = []
    try:
        with tempfile.TemporaryDirectory() as folder:
            doe.run_doe(os.path.join(folder, "warm.parquet"), 4 * chunk, client=client, **kwargs)

            fresh_path = os.path.join(folder, "fresh.parquet")
            first = doe.run_doe(fresh_path, n, client=client, **kwargs)
            reference = doe.read_doe(fresh_path)
            print(f"  undisturbed: {first.seconds:.1f} s (load {_load()})", flush=True)
            first_load = _load()

            # 2. one worker killed at mid-run
            killed_path = os.path.join(folder, "killed.parquet")
            pids = client.run(os.getpid)
            victim = sorted(pids.items())[0]
            report: dict = {}
            watcher = _when_half_saved(doe.parts_folder(killed_path), n_chunks,
                                       lambda: os.kill(victim[1], signal.SIGKILL), report)
            killed = doe.run_doe(killed_path, n, client=client, **kwargs)
            report["stop"] = True
            watcher.join()
            same = reference.equals(doe.read_doe(killed_path))
            rows.append({"run": f"one worker killed at {report['saved_chunks']}/{n_chunks} chunks",
                         "designs computed": n, "wall time [s]": killed.seconds,
                         "file": "identical" if same else "DIFFERENT", "load": _load()})
            print(f"  one worker killed: {killed.seconds:.1f} s (load {_load()})", flush=True)
            client.wait_for_workers(2, timeout=120)
            doe.run_doe(os.path.join(folder, "warm2.parquet"), 4 * chunk, client=client, **kwargs)  # the new worker

            # 3. interrupted by Ctrl-C at mid-run, then resumed
            resumed_path = os.path.join(folder, "resumed.parquet")
            report = {}
            main_thread = threading.main_thread().ident
            watcher = _when_half_saved(doe.parts_folder(resumed_path), n_chunks,
                                       lambda: signal.pthread_kill(main_thread, signal.SIGINT), report)
            start = time.perf_counter()
            try:
                doe.run_doe(resumed_path, n, client=client, **kwargs)
                raise RuntimeError("the DoE finished before it was interrupted")
            except doe.DoEInterrupted as stopped:
                interrupted_s = time.perf_counter() - start
                stop_s = time.perf_counter() - report["at"]
                saved = stopped.designs_saved
            watcher.join()
            resumed = doe.run_doe(resumed_path, n, resume=True, client=client, **kwargs)
            same = reference.equals(doe.read_doe(resumed_path))
            rows.append({"run": f"interrupted (Ctrl-C) at {report['saved_chunks']}/{n_chunks} chunks",
                         "designs computed": saved, "wall time [s]": interrupted_s,
                         "file": f"{saved} designs saved; stopped {stop_s:.2f} s after the signal", "load": _load()})
            rows.append({"run": "  its resume (resume=True)", "designs computed": resumed.designs_computed,
                         "wall time [s]": resumed.seconds,
                         "file": "identical" if same else "DIFFERENT", "load": _load()})
            print(f"  interrupted and resumed: {interrupted_s:.1f} s + {resumed.seconds:.1f} s (load {_load()})",
                  flush=True)

            # the undisturbed run again, so that the reference is the mean of a run before the
            # faults and one after them (the machine's load changes during the benchmark)
            doe.run_doe(os.path.join(folder, "warm3.parquet"), 4 * chunk, client=client, **kwargs)
            again_path = os.path.join(folder, "again.parquet")
            again = doe.run_doe(again_path, n, client=client, **kwargs)
            assert reference.equals(doe.read_doe(again_path))
            again_load = _load()
            print(f"  undisturbed again: {again.seconds:.1f} s (load {again_load})", flush=True)
    finally:
        client.close()
        cluster.close()

    fresh_s = (first.seconds + again.seconds) / 2
    rows.insert(0, {"run": "undisturbed, before the faults", "designs computed": n, "wall time [s]": first.seconds,
                    "against the fresh run": f"{100 * first.seconds / fresh_s:.0f} %", "file": "reference",
                    "load": first_load})
    rows.insert(1, {"run": "undisturbed, after them", "designs computed": n, "wall time [s]": again.seconds,
                    "against the fresh run": f"{100 * again.seconds / fresh_s:.0f} %", "file": "identical",
                    "load": again_load})
    rows.insert(2, {"run": "the fresh run: their mean", "designs computed": n, "wall time [s]": fresh_s,
                    "against the fresh run": "100 %", "file": "", "load": ""})
    for row in rows[3:]:
        if row["run"].startswith("one worker killed"):
            extra = row["wall time [s]"] - fresh_s
            row["against the fresh run"] = f"{100 * row['wall time [s]'] / fresh_s:.0f} % ({extra:+.1f} s)"
        else:
            row["against the fresh run"] = f"{100 * row['wall time [s]'] / fresh_s:.0f} %"
    ratio = resumed.seconds / fresh_s

    frame = pd.DataFrame(rows)
    frame["wall time [s]"] = frame["wall time [s]"].round(1)
    with pd.option_context("display.width", 250, "display.max_colwidth", 80):
        print(f"\nA Sobol DoE of {n:,} designs in configuration(s) {', '.join(map(str, configurations))} (one "
              f"configuration to keep the run short; no S), {n_chunks} chunks of {chunk} designs, on a Dask "
              "LocalCluster of 2 worker processes (this machine's 2 cores, shared):")
        print(frame.to_string(index=False))
    resumed_fraction = resumed.designs_computed / n
    verdict = "met" if ratio <= 0.55 else "NOT met"
    print(f"\nresume after a {100 * (1 - resumed_fraction):.0f} % interruption ({100 * resumed_fraction:.0f} % of "
          f"the designs left): {100 * ratio:.0f} % of the fresh run's time (goal <= 55 %: {verdict}); "
          f"a lost worker cost {killed.seconds - fresh_s:+.1f} s ({100 * (killed.seconds / fresh_s - 1):+.0f} %)")
    print(f"load average at end: {_load()}")


if __name__ == "__main__":
    main()
