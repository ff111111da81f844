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

The machine's 2 cores are shared with other jobs, whose load changes the wall times by tens of
per cent from one run to the next. Each run therefore also reports the CPU time it took (user +
system, of this process and of every worker process, the killed one counted up to its death:
psutil), which the other jobs change much less; the goals are judged on both.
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


def _cpu_by_pid() -> dict:
    """CPU seconds (user + system) of this process and of its children (the workers)."""
    import psutil

    me = psutil.Process()
    out = {}
    for process in [me] + me.children(recursive=True):
        try:
            times = process.cpu_times()
        except psutil.NoSuchProcess:
            continue
        out[process.pid] = times.user + times.system
    return out


class _Meter:
    """Wall and CPU time of one run; ``kill(pid)`` kills a worker, its CPU time kept."""

    def __init__(self):
        self.lost_cpu = 0.0

    def __enter__(self):
        self.cpu0, self.wall0 = _cpu_by_pid(), time.perf_counter()
        return self

    def kill(self, pid: int) -> None:
        import psutil

        times = psutil.Process(pid).cpu_times()
        self.lost_cpu += times.user + times.system - self.cpu0.get(pid, 0.0)
        os.kill(pid, signal.SIGKILL)

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self.wall0
        after = _cpu_by_pid()
        self.cpu = self.lost_cpu + sum(v - self.cpu0.get(pid, 0.0) for pid, v in after.items())
        return False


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

    from microscope_support import parallel
    from microscope_support.studies import doe

    n, chunk = args.designs, args.chunk_size
    n_chunks = len(parallel.chunk_slices(n, chunk))
    kwargs = dict(configurations=configurations, chunk_size=chunk, seed=0, progress=False)
    print(f"load average at start: {_load()} (2 cores, shared)", flush=True)
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1")
    client = Client(cluster)
    runs = {}

    def record(name, meter, designs, file, extra=""):
        runs[name] = {
            "run": name,
            "designs computed": designs,
            "wall time [s]": meter.wall,
            "CPU time [s]": meter.cpu,
            "file": file + extra,
            "load": _load(),
        }
        print(f"  {name}: {meter.wall:.1f} s wall, {meter.cpu:.1f} s CPU (load {_load()})", flush=True)

    try:
        with tempfile.TemporaryDirectory() as folder:

            def warm():
                doe.run_doe(os.path.join(folder, "warm.parquet"), 4 * chunk, client=client, **kwargs)

            warm()
            fresh_path = os.path.join(folder, "fresh.parquet")
            with _Meter() as meter:
                doe.run_doe(fresh_path, n, client=client, **kwargs)
            reference = doe.read_doe(fresh_path)
            record("undisturbed, before the faults", meter, n, "reference")

            # 2. one worker killed at mid-run (SIGKILL)
            killed_path = os.path.join(folder, "killed.parquet")
            victim = sorted(client.run(os.getpid).values())[0]
            report: dict = {}
            with _Meter() as meter:
                watcher = _when_half_saved(doe.parts_folder(killed_path), n_chunks, lambda: meter.kill(victim), report)
                doe.run_doe(killed_path, n, client=client, **kwargs)
                report["stop"] = True
                watcher.join()
            record(
                f"one worker killed at {report['saved_chunks']}/{n_chunks} chunks",
                meter,
                n,
                "identical" if reference.equals(doe.read_doe(killed_path)) else "DIFFERENT",
            )
            client.wait_for_workers(2, timeout=120)
            warm()  # the nanny's new worker

            # 3. interrupted by Ctrl-C at mid-run, then resumed
            resumed_path = os.path.join(folder, "resumed.parquet")
            report = {}
            main_thread = threading.main_thread().ident
            with _Meter() as meter:
                watcher = _when_half_saved(
                    doe.parts_folder(resumed_path),
                    n_chunks,
                    lambda: signal.pthread_kill(main_thread, signal.SIGINT),
                    report,
                )
                try:
                    doe.run_doe(resumed_path, n, client=client, **kwargs)
                    raise RuntimeError("the DoE finished before it was interrupted")
                except doe.DoEInterrupted as stopped:
                    stop_s = time.perf_counter() - report["at"]
                    saved = stopped.designs_saved
                watcher.join()
            record(
                f"interrupted (Ctrl-C) at {report['saved_chunks']}/{n_chunks} chunks",
                meter,
                saved,
                f"{saved} designs saved; stopped {stop_s:.2f} s after the signal",
            )
            with _Meter() as meter:
                resumed = doe.run_doe(resumed_path, n, resume=True, client=client, **kwargs)
            record(
                "  its resume (resume=True)",
                meter,
                resumed.designs_computed,
                "identical" if reference.equals(doe.read_doe(resumed_path)) else "DIFFERENT",
            )

            # the undisturbed run again: the fresh run's time is the mean of one before the
            # faults and one after them (the machine's load drifts)
            warm()
            again_path = os.path.join(folder, "again.parquet")
            with _Meter() as meter:
                doe.run_doe(again_path, n, client=client, **kwargs)
            record(
                "undisturbed, after them",
                meter,
                n,
                "identical" if reference.equals(doe.read_doe(again_path)) else "DIFFERENT",
            )
    finally:
        client.close()
        cluster.close()

    before, after = runs["undisturbed, before the faults"], runs["undisturbed, after them"]
    fresh = {key: (before[key] + after[key]) / 2 for key in ("wall time [s]", "CPU time [s]")}
    order = [before["run"], after["run"]]
    rows = [runs[k] for k in order]
    rows.append({"run": "the fresh run: their mean", "designs computed": n, **fresh, "file": "", "load": ""})
    rows += [row for key, row in runs.items() if key not in order]
    for row in rows:
        row["wall vs fresh"] = f"{100 * row['wall time [s]'] / fresh['wall time [s]']:.0f} %"
        row["CPU vs fresh"] = f"{100 * row['CPU time [s]'] / fresh['CPU time [s]']:.0f} %"
    frame = pd.DataFrame(rows)[
        ["run", "designs computed", "wall time [s]", "wall vs fresh", "CPU time [s]", "CPU vs fresh", "file", "load"]
    ]
    frame["wall time [s]"] = frame["wall time [s]"].round(1)
    frame["CPU time [s]"] = frame["CPU time [s]"].round(1)
    killed = next(row for row in rows if row["run"].startswith("one worker killed"))
    resume = runs["  its resume (resume=True)"]
    with pd.option_context("display.width", 250, "display.max_colwidth", 80):
        print(
            f"\nA Sobol DoE of {n:,} designs in configuration(s) {', '.join(map(str, configurations))} (one "
            f"configuration to keep the run short; no S), {n_chunks} chunks of {chunk} designs, on a Dask "
            "LocalCluster of 2 worker processes (this machine's 2 cores, shared):"
        )
        print(frame.to_string(index=False))
    left = resume["designs computed"] / n
    for label, key in (("wall", "wall time [s]"), ("CPU", "CPU time [s]")):
        ratio = resume[key] / fresh[key]
        extra = killed[key] - fresh[key]
        print(
            f"{label}: the resume after a {100 * (1 - left):.0f} % interruption ({100 * left:.0f} % of the designs "
            f"left) took {100 * ratio:.0f} % of the fresh run (goal <= 55 %: {'met' if ratio <= 0.55 else 'NOT met'}); "
            f"the lost worker cost {extra:+.1f} s ({100 * extra / fresh[key]:+.0f} %)"
        )
    print(f"load average at end: {_load()}")


if __name__ == "__main__":
    main()
