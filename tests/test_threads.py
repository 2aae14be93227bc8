"""BLAS thread limits around symrotor's numerical entry points."""

from __future__ import annotations

from threadpoolctl import threadpool_info

from symrotor.threads import limited_blas


def _blas_threads() -> set[int]:
    import scipy.linalg  # noqa: F401  (numpy and scipy load their BLAS on first use)

    return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}


def test_limit_applies_inside_and_is_restored(monkeypatch):
    before = _blas_threads()
    seen = limited_blas(_blas_threads)()
    assert seen == {1}
    assert _blas_threads() == before
    monkeypatch.setenv("SYMROTOR_BLAS_THREADS", "0")
    assert limited_blas(_blas_threads)() == before


def test_modal_runs_limited(example, monkeypatch):
    import symrotor.analysis.modal as modal_mod

    seen = []
    real = modal_mod.eigen

    def spy(*a, **k):
        seen.append(_blas_threads())
        return real(*a, **k)

    monkeypatch.setattr(modal_mod, "eigen", spy)
    modal_mod.modal(example("ex51_uniform_ss.toml"), 0.0)
    assert seen == [{1}]
