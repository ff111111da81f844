"""Timing helpers shared by the benchmark scripts (wall clock, one process)."""

import subprocess
import sys
import time

import numpy as np


def median_time(func, repeat=200, warmup=5):
    """Median wall-clock time [s] of ``func()`` over ``repeat`` calls after ``warmup``."""
    for _ in range(warmup):
        func()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def subprocess_time(code, env=None):
    """Wall-clock time [s] of a fresh Python process running ``code``."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
    return time.perf_counter() - start


def best_of(repeat, function):
    """(best wall-clock time [s] of ``repeat`` calls of ``function()``, its last result)."""
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return min(times), result
