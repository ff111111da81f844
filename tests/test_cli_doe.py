"""``microscope-support doe`` (issue 19): a DoE from the command line, resumable.

Exit codes as the other commands: 0 done, 1 a failure while running (an unreachable
scheduler), 2 bad input with a message naming the option and its allowed values (a resume
asking for another DoE names the option that differs and the file's value); 130 after
Ctrl-C, with the number of designs saved and the command that resumes. The file the command
writes equals ``run_doe``'s; interrupted with Ctrl-C on a Dask cluster and resumed with the
command it printed, the file equals an uninterrupted run's.
"""

import os
import re
import shlex
import signal
import socket
import subprocess
import sys
import time

import pandas as pd
import pytest

pytest.importorskip("pyarrow", reason="the DoE needs pyarrow")

from microscope_support import cli  # noqa: E402
from microscope_support.studies import doe  # noqa: E402


def _run(capsys, *argv):
    code = cli.main(["doe", *map(str, argv)])
    out, err = capsys.readouterr()
    return code, out, err


def test_doe_writes_the_file_run_doe_writes(tmp_path, capsys):
    path = tmp_path / "cli.parquet"
    code, out, err = _run(
        capsys, path, "--designs", 300, "--chunk-size", 64, "--configurations", "1,4", "--seed", 2, "--no-progress"
    )
    assert code == 0, err
    assert f"wrote {path}: 300 designs x 2 configuration(s) (300 computed now, serial)" in out
    reference = doe.run_doe(tmp_path / "api.parquet", 300, configurations=(1, 4), chunk_size=64, seed=2)
    pd.testing.assert_frame_equal(doe.read_doe(path), doe.read_doe(reference.path), check_exact=True)
    # --resume of a finished file of the same DoE: nothing computed, exit 0
    code, out, err = _run(
        capsys,
        path,
        "--designs",
        300,
        "--chunk-size",
        64,
        "--configurations",
        "1,4",
        "--seed",
        2,
        "--no-progress",
        "--resume",
    )
    assert code == 0 and "(0 computed now" in out
    # --resume asking for another DoE: exit 2, the option and both values named, the file kept
    code, out, err = _run(
        capsys, path, "--designs", 300, "--chunk-size", 64, "--configurations", "1,4", "--seed", 3, "--resume"
    )
    assert code == 2 and "--seed 3 differs from the file's 2" in err
    code, out, err = _run(
        capsys, path, "--designs", 400, "--chunk-size", 64, "--configurations", "4", "--seed", 2, "--resume"
    )
    assert code == 2 and "--designs 400 differs from the file's 300" in err
    assert "--configurations [4] differs from the file's [1, 4]" in err
    pd.testing.assert_frame_equal(doe.read_doe(path), doe.read_doe(reference.path), check_exact=True)


@pytest.mark.parametrize(
    "argv, expected",
    [
        (["--designs", "0"], "argument --designs/-n: 0 is out of range; allowed: an integer >= 1"),
        (["--designs", "ten"], "argument --designs/-n: 'ten' is not an integer"),
        (["--designs", "10", "--configurations", "7"], "--configurations '7': configuration 7 is not one of 1, 2, 3"),
        (
            ["--designs", "10", "--n-jobs", "0"],
            "argument --n-jobs/-j: 0 is out of range; allowed: an integer >= 1 or -1",
        ),
        (["--designs", "10", "--seed", "-1"], "argument --seed: -1 is out of range; allowed: an integer >= 0"),
        (["--designs", "10", "--method", "latin"], "argument --method: invalid choice: 'latin'"),
        (["--designs", "10", "--n-jobs", "2", "--scheduler", "tcp://127.0.0.1:1"], "not allowed with argument"),
        ([], "the following arguments are required: --designs"),
    ],
)
def test_bad_input_exits_2_naming_the_option(tmp_path, capsys, argv, expected):
    with pytest.raises(SystemExit) as exited:
        code = cli.main(["doe", str(tmp_path / "x.parquet"), *argv])
        raise SystemExit(code)
    err = capsys.readouterr().err
    assert exited.value.code == 2 and expected in err, err
    assert not (tmp_path / "x.parquet").exists()


def test_an_unreachable_scheduler_exits_1(tmp_path, capsys):
    with socket.socket() as sock:  # a port nobody listens on
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    code, out, err = _run(
        capsys, tmp_path / "x.parquet", "--designs", 10, "--scheduler", f"tcp://127.0.0.1:{port}", "--timeout", 1
    )
    assert code == 1 and f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}" in err, err


def test_ctrl_c_on_a_cluster_then_resume(tmp_path):
    """The command on a Dask cluster (a LocalCluster of this test), Ctrl-C once 3 chunks are
    saved: exit 130 saying how many designs are saved and the command to resume; that command
    finishes the file, equal to an uninterrupted run's."""
    distributed = pytest.importorskip("dask.distributed")
    path = tmp_path / "doe.parquet"
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1"
    ) as cluster:
        argv = [
            sys.executable,
            "-m",
            "microscope_support",
            "doe",
            str(path),
            "--designs",
            "8000",
            "--chunk-size",
            "128",
            "--seed",
            "4",
            "--scheduler",
            cluster.scheduler_address,
        ]
        process = subprocess.Popen(
            argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, start_new_session=True
        )
        parts = doe.parts_folder(path)
        deadline = time.monotonic() + 120
        while (
            process.poll() is None
            and time.monotonic() < deadline
            and not (parts.is_dir() and len(list(parts.glob("*.parquet"))) >= 3)
        ):
            time.sleep(0.001)
        assert process.poll() is None, process.communicate()[1][-3000:]
        os.killpg(process.pid, signal.SIGINT)
        stdout, stderr = process.communicate(timeout=120)
        assert process.returncode == 130, stderr[-3000:]
        saved = re.search(r"interrupted \(Ctrl-C\): (\d+) of 8000 designs are saved", stderr)
        assert saved and 3 * 128 <= int(saved[1]) < 8000, stderr[-3000:]
        command = re.search(r"Resume with:\n\s+(microscope-support doe .*--resume)", stderr)
        assert command, stderr[-3000:]
        resume = shlex.split(command[1])
        assert resume[:2] == ["microscope-support", "doe"] and "--scheduler" in resume
        run = subprocess.run(
            [sys.executable, "-m", "microscope_support", *resume[1:], "--no-progress"],
            capture_output=True,
            text=True,
            env=env,
            timeout=300,
        )
        assert run.returncode == 0, run.stderr[-3000:]
        assert "kept from the interrupted run" in run.stdout
    reference = doe.run_doe(tmp_path / "fresh.parquet", 8000, configurations=(4,), chunk_size=128, seed=4)
    pd.testing.assert_frame_equal(doe.read_doe(path), doe.read_doe(reference.path), check_exact=True)


def test_doe_on_joblib_processes(tmp_path, capsys):
    path = tmp_path / "joblib.parquet"
    code, out, err = _run(capsys, path, "--designs", 256, "--chunk-size", 64, "--n-jobs", 2, "--no-progress")
    assert code == 0 and "(256 computed now, joblib)" in out, err
    reference = doe.run_doe(tmp_path / "api.parquet", 256, chunk_size=64)
    pd.testing.assert_frame_equal(doe.read_doe(path), doe.read_doe(reference.path), check_exact=True)
