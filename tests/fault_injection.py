"""Faults injected into a Dask cluster, for tests/test_faults.py and benchmarks/benchmark_faults.py.

Dask worker plugins (``client.register_plugin``): installed on every worker, also on the
workers a nanny starts in place of a killed one. A worker "killed" here ends its own process
with SIGKILL at the moment it starts a task -- as the kernel's out-of-memory killer or a
pre-empted node would, without a chance to say goodbye.
"""

from __future__ import annotations

import os
import signal

from distributed.diagnostics.plugin import WorkerPlugin

__all__ = ["KillOneWorker", "PoisonChunk", "killed_pid"]


def _claim(path: str, text: str) -> bool:
    """Create ``path`` holding ``text`` if it does not exist (atomic across processes)."""
    try:
        descriptor = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return False
    try:
        os.write(descriptor, text.encode())
    finally:
        os.close(descriptor)
    return True


def _die() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


class KillOneWorker(WorkerPlugin):
    """The first worker to start its ``after``-th task kills itself, once for the whole
    cluster (the file ``marker``, holding the killed process's pid, says it happened)."""

    def __init__(self, marker, after: int = 2, prefix: str = "_apply_chunk"):
        self.marker, self.after, self.prefix = str(marker), int(after), prefix
        self.started = 0

    def setup(self, worker):
        self.started = 0

    def transition(self, key, start, finish, **kwargs):
        if finish != "executing" or not str(key).startswith(self.prefix):
            return
        self.started += 1
        if self.started >= self.after and not os.path.exists(self.marker) and _claim(self.marker, str(os.getpid())):
            _die()


class PoisonChunk(WorkerPlugin):
    """Once the file ``arm`` exists, the next chunk task started becomes poison: every worker
    that starts it kills itself (the task that kills every worker it lands on). ``claim``
    records the task's key."""

    def __init__(self, arm, claim, prefix: str = "_apply_chunk"):
        self.arm, self.claim, self.prefix = str(arm), str(claim), prefix

    def transition(self, key, start, finish, **kwargs):
        if finish != "executing" or not str(key).startswith(self.prefix) or not os.path.exists(self.arm):
            return
        if _claim(self.claim, str(key)):
            _die()
        with open(self.claim) as handle:
            if handle.read() == str(key):
                _die()


def killed_pid(marker) -> int | None:
    """The pid written by :class:`KillOneWorker`, or None if no worker was killed."""
    try:
        with open(marker) as handle:
            return int(handle.read())
    except (FileNotFoundError, ValueError):
        return None
