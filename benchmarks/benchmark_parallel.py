"""Studies on 2 cores three ways: serial, joblib (2 processes), Dask LocalCluster (2 workers).

Usage::

    .venv/bin/python -m benchmarks.benchmark_parallel [--sobol-samples 2048] [--chunk-size 256]
        [--large-sobol 16384] [--doe 32768]

Prints, in one run:

1. the 11,776-design sweep (a Sobol sample at N = 256: 256 x 46 designs, six
   configurations, S in configuration 4) and the Sobol analysis at N = ``--sobol-samples``
   (N x 46 designs, same measures, then SALib's indices), each serial, on 2 joblib processes
   and on a Dask ``LocalCluster`` of 2 worker processes (loopback, one thread each); the
   same chunks for all three (:mod:`microscope_support.parallel`), checked
   identical bit for bit; wall time, speed-up, scaling efficiency (serial / (2 x
   parallel)) and Dask's time against joblib's (goal: within 15 %);
2. the per-task overhead of each executor: the wall time of 200 empty tasks, per task, and
   what it is against one chunk's work;
3. with ``--large-sobol``: a Sobol analysis at that N on the Dask cluster (the README's
   worked example), its wall time and the time predicted for 64 workers from the measured
   cost per design; with ``--doe``: a streamed DoE of that many designs in all six
   configurations on the cluster, and the times predicted for 10^6 designs here and on 64
   workers.

One BLAS thread per process (set before numpy is imported; Dask's workers set it too). The
machine's 2 cores are shared with other jobs: the load average is printed with the times.
"""

from __future__ import annotations

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_variable] = "1"

import argparse  # noqa: E402
import math  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

SIX = (1, 2, 3, 4, 5, 6)


def _engine():
    try:
        from microscope_support.dynamics.engine import MEASURES, evaluate_rows
    except ImportError:  # pragma: no cover - before the refactor
        from microscope_support.studies.sweeps import MEASURES, evaluate_rows
    return evaluate_rows, MEASURES


def _noop(chunk):
    return chunk


def _sample_table(n_samples: int, seed: int = 1):
    from microscope_support import load_design
    from microscope_support.studies import sensitivity

    design = load_design()
    problem = sensitivity.model_problem(design)
    x = sensitivity.sobol_sample(problem, n_samples, seed)
    return problem, sensitivity.sample_parameter_table(problem, x, design)


def _run(values, names, chunk_size, **executor):
    from microscope_support import parallel

    evaluate_rows, measures = _engine()
    chunks = parallel.split_rows(values, chunk_size)
    start = time.perf_counter()
    out = parallel.map_chunks(evaluate_rows, chunks, args=(names, SIX, "literal", (4,)), chunk_argument=1, **executor)
    seconds = time.perf_counter() - start
    return parallel.concatenate(out, empty_shape=(0, len(SIX), len(measures))), seconds, len(chunks)


def _analyse(problem, measures, seed=1):
    from microscope_support.studies import sensitivity

    start = time.perf_counter()
    mean_settling = measures[:, :, 1].mean(axis=1)
    tables = (
        sensitivity.sobol_analyse(problem, mean_settling, seed),
        sensitivity.sobol_analyse(problem, measures[:, SIX.index(4), 0], seed),
    )
    return tables, time.perf_counter() - start


def _overhead(n_tasks=200, **executor):
    from microscope_support import parallel

    chunks = [np.zeros(4) for _ in range(n_tasks)]
    parallel.map_chunks(_noop, chunks[:10], **executor)  # warm
    start = time.perf_counter()
    parallel.map_chunks(_noop, chunks, **executor)
    return (time.perf_counter() - start) / n_tasks


def _load() -> str:
    return f"{os.getloadavg()[0]:.1f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sobol-samples", type=int, default=2048, help="N of the Sobol run (power of 2)")
    parser.add_argument("--chunk-size", type=int, default=256, help="designs per task")
    parser.add_argument(
        "--sweep-samples", type=int, default=256, help="N of the sweep's Sobol sample (256: 11,776 designs)"
    )
    parser.add_argument("--large-sobol", type=int, default=0, help="also a Sobol run at this N on the cluster")
    parser.add_argument("--doe", type=int, default=0, help="also a 6-configuration DoE of this many designs")
    parser.add_argument(
        "--skip-serial-sobol",
        action="store_true",
        help="estimate the serial Sobol time from the sweep's cost per design",
    )
    args = parser.parse_args()

    from dask.distributed import Client, LocalCluster

    pd.set_option("display.width", 200)
    print(f"load average at start: {_load()} (2 cores, shared)", flush=True)
    start = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1")
    client = Client(cluster)
    print(f"Dask LocalCluster of 2 worker processes started in {time.perf_counter() - start:.1f} s", flush=True)
    executors = {"serial": {}, "joblib, 2 processes": {"n_jobs": 2}, "Dask, 2 workers": {"client": client}}
    rows, tasks = [], []
    try:
        # warm every executor (imports, generated model, joblib's processes)
        problem, warm = _sample_table(8)
        for executor in executors.values():
            _run(warm.to_numpy(), tuple(warm.columns), args.chunk_size, **executor)

        sweep_n = args.sweep_samples
        studies = [(f"sweep of {sweep_n * 46:,} designs (Sobol sample, N = {sweep_n})", sweep_n)]
        studies.append((f"Sobol analysis, N = {args.sobol_samples}", args.sobol_samples))
        cost_per_design = None
        for label, n in studies:
            problem, table = _sample_table(n)
            names, values = tuple(table.columns), table.to_numpy()
            reference, times = None, {}
            for name, executor in executors.items():
                if name == "serial" and args.skip_serial_sobol and n != sweep_n:
                    times[name] = cost_per_design * len(values)
                    rows.append(
                        {
                            "study": label,
                            "designs": len(values),
                            "executor": "serial (estimated)",
                            "tasks": math.ceil(len(values) / args.chunk_size),
                            "seconds": times[name],
                            "identical": "–",
                            "load": _load(),
                        }
                    )
                    continue
                measures, seconds, n_chunks = _run(values, names, args.chunk_size, **executor)
                analysis = ""
                if n != sweep_n:
                    (_, _), analysis_s = _analyse(problem, measures)
                    analysis = f"{analysis_s:.1f}"
                if reference is None:
                    reference = measures
                identical = np.array_equal(reference, measures, equal_nan=True)
                times[name] = seconds
                rows.append(
                    {
                        "study": label,
                        "designs": len(values),
                        "executor": name,
                        "tasks": n_chunks,
                        "seconds": seconds,
                        "identical": "yes" if identical else "NO",
                        "analysis_s": analysis,
                        "load": _load(),
                    }
                )
                print(f"  {label}, {name}: {seconds:.1f} s (load {_load()})", flush=True)
                if name == "serial" and n == sweep_n:
                    cost_per_design = seconds / len(values)
            serial = times["serial"]
            for row in rows[-3:]:
                row["speed_up"] = serial / row["seconds"]
                row["efficiency_pct"] = 100 * serial / (2 * row["seconds"]) if row["executor"] != "serial" else 100.0
            dask_vs_joblib = 100 * (times["Dask, 2 workers"] / times["joblib, 2 processes"] - 1)
            tasks.append((label, dask_vs_joblib))

        frame = pd.DataFrame(rows)
        frame["seconds"] = frame["seconds"].round(2)
        frame["speed_up"] = frame["speed_up"].round(2)
        frame["efficiency_pct"] = frame["efficiency_pct"].round(0)
        print(
            "\nWall time on this machine (2 cores; six configurations, S in configuration 4; "
            f"chunks of {args.chunk_size} designs, the same for every executor):"
        )
        print(frame.to_string(index=False))
        for label, pct in tasks:
            verdict = "within" if pct <= 15 else "NOT within"
            print(f"  {label}: Dask {pct:+.1f} % against joblib ({verdict} the 15 % goal)")

        print("\nPer-task overhead (200 empty tasks):")
        chunk_work = cost_per_design * args.chunk_size
        for name, executor in executors.items():
            per_task = _overhead(**executor)
            print(
                f"  {name}: {per_task * 1e3:.2f} ms per task = {100 * per_task / chunk_work:.2f} % of a "
                f"{args.chunk_size}-design chunk's work ({chunk_work:.2f} s)"
            )
        dask_overhead = _overhead(client=client)
        print(
            f"\ncost per design (6 configurations, S in 4), serial: {cost_per_design * 1e3:.3f} ms "
            f"= {cost_per_design / 6 * 1e3:.3f} ms per design and configuration (S included)"
        )

        if args.large_sobol:
            n = args.large_sobol
            problem, table = _sample_table(n)
            names, values = tuple(table.columns), table.to_numpy()
            start = time.perf_counter()
            measures, seconds, n_chunks = _run(values, names, args.chunk_size, client=client)
            _, analysis_s = _analyse(problem, measures)
            total = time.perf_counter() - start
            # the cost per design and core measured by this run itself (2 workers busy)
            per_design_core = seconds * 2 / len(values)
            per_task = per_design_core * args.chunk_size + dask_overhead
            predicted64 = math.ceil(n_chunks / 64) * per_task + analysis_s
            print(
                f"\nSobol analysis at N = {n} ({len(values)} designs x 6 configurations, {n_chunks} tasks) on the "
                f"2-worker cluster: {total:.0f} s ({seconds:.0f} s evaluations, {analysis_s:.1f} s analysis; "
                f"load {_load()}); predicted on 64 workers: {predicted64:.0f} s "
                f"({math.ceil(n_chunks / 64)} rounds of {per_task:.2f} s tasks + the analysis; "
                f"{per_design_core * 1e3:.2f} ms per design and core measured here)"
            )

        if args.doe:
            from microscope_support.studies import doe

            with tempfile.TemporaryDirectory() as folder:
                result = doe.run_doe(
                    os.path.join(folder, "doe.parquet"), args.doe, configurations=SIX, chunk_size=2048, client=client
                )
                size_mb = os.path.getsize(result.path) / 1e6
            per_evaluation = result.seconds * 2 / result.evaluations  # per core
            here = doe.predicted_doe_seconds(
                10**6, 6, per_evaluation, workers=2, chunk_size=2048, task_overhead_s=dask_overhead
            )
            wide = doe.predicted_doe_seconds(
                10**6, 6, per_evaluation, workers=64, chunk_size=2048, task_overhead_s=dask_overhead
            )
            print(
                f"\nDoE of {args.doe} designs x 6 configurations (no S) streamed to Parquet on the cluster: "
                f"{result.seconds:.1f} s, {size_mb:.1f} MB (load {_load()}); "
                f"{per_evaluation * 1e3:.3f} ms per design and configuration and core"
            )
            print(
                f"  predicted for 10^6 designs x 6 configurations: {here / 60:.1f} min on these 2 cores, "
                f"{wide:.0f} s on 64 workers"
            )
    finally:
        client.close()
        cluster.close()
    print(f"load average at end: {_load()}")


if __name__ == "__main__":
    main()
