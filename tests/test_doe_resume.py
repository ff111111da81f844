"""An interrupted design of experiments resumes (studies/doe.py, issue 19).

- A subprocess running a DoE is killed (SIGKILL, no chance to clean up) at several points:
  after the first part, part-way, and once every part is there (while or after the file is
  assembled); after each kill what was saved is readable, and a resume continues it. The
  file finally written equals an uninterrupted run's, row for row and bit for bit
  (``assert_frame_equal(check_exact=True)``), with the same stored plan.
- Ctrl-C in the middle (a KeyboardInterrupt raised while a chunk is computed) says how many
  designs are saved and how to resume; a resume asking for another plan is refused, naming
  every field that differs (stored against asked); a part cut short, a temporary part and a
  half-written final file are discarded.
- Without pyarrow, run_doe says which extra to install.
"""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pandas as pd
import pytest

pytest.importorskip("pyarrow", reason="the DoE needs pyarrow")

import microscope_support  # noqa: E402
from microscope_support import load_design  # noqa: E402
from microscope_support import parallel  # noqa: E402
from microscope_support.studies import doe  # noqa: E402

N, CHUNK = 2000, 64  # 32 chunks (31 of 64 designs, one of 16), configuration 4
N_CHUNKS = -(-N // CHUNK)
KWARGS = dict(configurations=(4,), chunk_size=CHUNK, seed=5, progress=False)


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """The uninterrupted run."""
    path = tmp_path_factory.mktemp("fresh") / "fresh.parquet"
    result = doe.run_doe(path, N, **KWARGS)
    assert result.designs_computed == N and not doe.parts_folder(path).exists()
    return doe.read_doe(path), doe.read_doe_metadata(path)


def _same_as_fresh(path, fresh):
    frame, plan = fresh
    pd.testing.assert_frame_equal(doe.read_doe(path), frame, check_exact=True)
    assert doe.read_doe_metadata(path) == plan
    assert not doe.parts_folder(path).exists()
    assert not path.with_name(path.name + ".partial").exists()


_SCRIPT = textwrap.dedent("""
    import sys
    from microscope_support.studies import doe
    doe.run_doe(sys.argv[1], int(sys.argv[2]), configurations=(4,), chunk_size=int(sys.argv[3]), seed=5,
                resume=sys.argv[4] == "resume", progress=False)
""")


def _run_and_kill(path, parts_before_kill: int, resume: bool) -> bool:
    """Run a DoE in a subprocess, SIGKILL it once ``parts_before_kill`` parts are saved;
    True if it was killed before it finished."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    process = subprocess.Popen(
        [sys.executable, "-c", _SCRIPT, str(path), str(N), str(CHUNK), "resume" if resume else "fresh"],
        env=env,
        stderr=subprocess.PIPE,
        text=True,
    )
    parts = doe.parts_folder(path)
    deadline = time.monotonic() + 120
    try:
        while process.poll() is None and time.monotonic() < deadline:
            if parts.is_dir() and len(list(parts.glob("*.parquet"))) >= parts_before_kill:
                break
            time.sleep(0.001)
        killed = process.poll() is None
        process.send_signal(signal.SIGKILL)
        _, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    assert killed or process.returncode == 0, stderr[-3000:]
    return killed


def test_a_killed_doe_resumes_to_the_uninterrupted_file(tmp_path, fresh):
    path = tmp_path / "doe.parquet"
    assert _run_and_kill(path, 1, resume=False)
    assert not path.exists()  # the file is written only at the end
    with pytest.warns(doe.UnfinishedDoEWarning):
        saved = doe.read_doe(path)  # what was saved is readable
    assert len(saved) >= CHUNK and len(saved) % CHUNK == 0
    pd.testing.assert_frame_equal(saved, fresh[0].iloc[: len(saved)], check_exact=True)

    assert _run_and_kill(path, 12, resume=True)  # part-way through the resumed run
    with pytest.warns(doe.UnfinishedDoEWarning):
        assert len(doe.read_doe(path)) >= 12 * CHUNK

    _run_and_kill(path, N_CHUNKS, resume=True)  # every part there: killed while assembling, or done
    result = doe.run_doe(path, N, resume=True, **KWARGS)
    assert result.n_designs == N and result.designs_computed <= N - 12 * CHUNK
    _same_as_fresh(path, fresh)


def _interrupt_after(monkeypatch, calls: int):
    """Ctrl-C while the ``calls``-th chunk is computed (the serial executor runs it here)."""
    evaluate = doe.evaluate_chunk
    count = {"n": 0}

    def interrupted(bounds, spec):
        count["n"] += 1
        if count["n"] == calls:
            raise KeyboardInterrupt
        return evaluate(bounds, spec)

    monkeypatch.setattr(doe, "evaluate_chunk", interrupted)


def test_ctrl_c_says_what_is_saved_and_another_plan_is_refused(tmp_path, fresh, monkeypatch):
    path = tmp_path / "doe.parquet"
    with monkeypatch.context() as patch:
        _interrupt_after(patch, 4)
        with pytest.raises(doe.DoEInterrupted) as caught:
            doe.run_doe(path, N, **KWARGS)
    assert isinstance(caught.value, KeyboardInterrupt)
    message = str(caught.value)
    assert f"{3 * CHUNK} of {N} designs (3 of {N_CHUNKS} chunks) are saved" in message
    assert "resume=True" in message and "--resume" in message
    assert caught.value.designs_saved == 3 * CHUNK and caught.value.parts == doe.parts_folder(path)

    asked_otherwise = {
        "seed": (dict(KWARGS, seed=6), "seed: stored 5, asked 6"),
        "configurations": (dict(KWARGS, configurations=(1, 4)), "configurations: stored [4], asked [1, 4]"),
        "chunk_size": (dict(KWARGS, chunk_size=128), "chunk_size: stored 64, asked 128"),
        "method": (dict(KWARGS, method="random"), "method: stored 'sobol', asked 'random'"),
        "design": (dict(KWARGS, design=load_design().with_values(Mmic=12.0)), "design values differ: Mmic stored"),
        "bounds": (dict(KWARGS, design=load_design().with_values(TAy=6.0e4)), "bounds: stored"),
    }
    for field, (kwargs, text) in asked_otherwise.items():
        with pytest.raises(doe.DoEResumeError) as refused:
            doe.run_doe(path, N, resume=True, **kwargs)
        assert text in str(refused.value), (field, str(refused.value))
        assert field in [d[0] for d in refused.value.differences]
    with pytest.raises(doe.DoEResumeError, match=f"n_designs: stored {N}, asked {N + 1}"):
        doe.run_doe(path, N + 1, resume=True, **KWARGS)
    stored = microscope_support.__version__
    monkeypatch.setattr(microscope_support, "__version__", "99.0")
    with pytest.raises(doe.DoEResumeError, match=f"version: stored '{stored}', asked '99.0'"):
        doe.run_doe(path, N, resume=True, **KWARGS)
    monkeypatch.undo()
    assert len(list(doe.parts_folder(path).glob("*.parquet"))) == 3  # a refusal changes nothing

    result = doe.run_doe(path, N, resume=True, **KWARGS)
    assert result.designs_computed == N - 3 * CHUNK and result.designs_resumed == 3 * CHUNK
    _same_as_fresh(path, fresh)
    # a finished file of another plan is refused too, and left as it is
    with pytest.raises(doe.DoEResumeError, match="seed: stored 5, asked 6"):
        doe.run_doe(path, N, resume=True, **dict(KWARGS, seed=6))
    assert doe.run_doe(path, N, resume=True, **KWARGS).designs_computed == 0
    _same_as_fresh(path, fresh)


def test_a_part_cut_short_and_temporary_files_are_discarded(tmp_path, fresh, monkeypatch):
    path = tmp_path / "doe.parquet"
    with monkeypatch.context() as patch:
        _interrupt_after(patch, 7)
        with pytest.raises(doe.DoEInterrupted):
            doe.run_doe(path, N, **KWARGS)
    parts = doe.parts_folder(path)
    files = sorted(parts.glob("*.parquet"))
    assert len(files) == 6
    data = files[-1].read_bytes()
    files[-1].write_bytes(data[: len(data) // 2])  # a part cut short
    (parts / "rows-000000000448-000000000512.parquet.tmp").write_bytes(b"PAR1 half a part")
    path.with_name(path.name + ".partial").write_bytes(b"PAR1 half a file")  # killed while assembling
    result = doe.run_doe(path, N, resume=True, **KWARGS)
    assert result.designs_computed == N - 5 * CHUNK
    _same_as_fresh(path, fresh)


def test_resume_with_nothing_to_resume_runs_the_doe(tmp_path, fresh):
    path = tmp_path / "doe.parquet"
    assert doe.run_doe(path, N, resume=True, **KWARGS).designs_computed == N
    _same_as_fresh(path, fresh)


def test_a_study_interrupted_in_this_process_says_how_far_it_got(monkeypatch):
    def interrupted(chunk):
        if chunk == 3:
            raise KeyboardInterrupt
        return chunk

    with pytest.raises(parallel.StudyInterrupted, match="after 2 of 5 chunks had finished") as caught:
        parallel.map_chunks(interrupted, [1, 2, 3, 4, 5])
    assert (caught.value.chunks_done, caught.value.chunks_total) == (2, 5)


def test_run_doe_without_pyarrow_names_the_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow -> ImportError
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    with pytest.raises(parallel.MissingExtraError, match=r"pip install 'microscope_support\[cluster\]'") as caught:
        doe.run_doe(tmp_path / "doe.parquet", 10)
    assert isinstance(caught.value, ImportError) and "pyarrow" in str(caught.value)
    assert not (tmp_path / "doe.parquet").exists() and not doe.parts_folder(tmp_path / "doe.parquet").exists()
