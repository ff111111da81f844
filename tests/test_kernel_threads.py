"""The chapter kernels run with one BLAS thread (book.build.KERNEL_THREADS_ENV)."""

import os

from microscope_support.book import build


def test_kernel_environment_has_one_blas_thread_and_is_restored(monkeypatch):
    for name in build.KERNEL_THREADS_ENV:
        monkeypatch.delenv(name, raising=False)
    with build._kernel_threads_env():
        assert {name: os.environ[name] for name in build.KERNEL_THREADS_ENV} == build.KERNEL_THREADS_ENV
        assert os.environ["OPENBLAS_NUM_THREADS"] == "1"
    assert not any(name in os.environ for name in build.KERNEL_THREADS_ENV)


def test_a_thread_count_the_user_set_is_kept(monkeypatch):
    for name in build.KERNEL_THREADS_ENV:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "4")
    with build._kernel_threads_env():
        assert os.environ["OPENBLAS_NUM_THREADS"] == "4"
        assert os.environ["OMP_NUM_THREADS"] == "1"
    assert os.environ["OPENBLAS_NUM_THREADS"] == "4"
    assert "OMP_NUM_THREADS" not in os.environ
