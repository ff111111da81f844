"""Ctrl-C during a study (issue 19): it stops within a chunk's time, leaves no process behind
and says what was finished -- serially, on joblib processes and on a Dask LocalCluster.

Each study runs in a subprocess of its own session; the test sends SIGINT to the whole
process group, as Ctrl-C in a terminal does (the joblib and Dask worker processes receive it
too). The study is a Sobol analysis at N = 256 (11,776 designs in six configurations, 46
chunks of 256; about 30 s serially), after a tiny one that warms the imports and the workers:
it cannot finish in the 2 s it is given. Checked: the
package's StudyInterrupted is raised within 5 s of the signal (a chunk takes ~0.7 s here on
an idle machine; 5 s leaves room for a loaded one), its message counts the chunks finished
(fewer than 46), "finished" is never printed, and every child process of the study (joblib's
loky workers, Dask's worker processes) is gone within 10 s of the study's exit.
"""

import os
import re
import signal
import subprocess
import sys
import textwrap
import time

import pytest

psutil = pytest.importorskip("psutil", reason="the orphan check needs psutil")

_STUDY = textwrap.dedent("""
    import sys, time
    from microscope_support import parallel
    from microscope_support.studies import sensitivity

    KWARGS = dict(configurations=(1, 2, 3, 4, 5, 6), objective_configuration=4, progress=False)

    def study(**executor):
        sensitivity.model_sensitivity(8, 1, num_resamples=10, **executor, **KWARGS)  # imports, workers warm
        print("started", flush=True)
        try:
            sensitivity.model_sensitivity(256, 1, **executor, **KWARGS)
        except parallel.StudyInterrupted as error:
            print(f"stopped at {time.time()!r}: {error}", file=sys.stderr, flush=True)
            raise
        print("finished", flush=True)

    if __name__ == "__main__":
        executor = sys.argv[1]
        if executor == "dask":
            from dask.distributed import Client, LocalCluster
            with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                              host="127.0.0.1") as cluster, Client(cluster) as client:
                client.submit(sum, [1, 2]).result()          # the workers are up
                study(client=client)
        else:
            study(n_jobs=2 if executor == "joblib" else 1)
""")


@pytest.mark.parametrize("executor", ["serial", "joblib", "dask"])
def test_ctrl_c_stops_a_study_promptly_and_leaves_no_process(executor, tmp_path):
    script = tmp_path / "study.py"
    script.write_text(_STUDY)
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    process = subprocess.Popen(
        [sys.executable, str(script), executor],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
    )
    try:
        assert process.stdout.readline().strip() == "started"
        time.sleep(2.0)
        children = psutil.Process(process.pid).children(recursive=True)
        if executor != "serial":
            assert children, "the parallel study has no worker processes to check"
        sent = time.time()
        os.killpg(process.pid, signal.SIGINT)  # Ctrl-C: the whole foreground process group
        stdout, stderr = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    stop = re.search(r"stopped at ([0-9.]+): (.*)", stderr)
    assert stop, stderr[-3000:]
    assert float(stop[1]) - sent < 5.0, f"stopped {float(stop[1]) - sent:.1f} s after Ctrl-C"
    counted = re.search(r"study interrupted \(Ctrl-C\) after (\d+) of (\d+) chunks had finished", stop[2])
    assert counted, stop[2]
    assert int(counted[2]) == 46 and int(counted[1]) < 46
    assert "StudyInterrupted" in stderr and "finished" not in stdout
    assert process.returncode != 0
    _, alive = psutil.wait_procs(children, timeout=10)
    assert not alive, f"processes left behind: {alive}"
