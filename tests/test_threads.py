"""BLAS thread limits around symrotor's numerical entry points."""

from __future__ import annotations

import pytest
from threadpoolctl import threadpool_info, threadpool_limits

from symrotor.threads import limited_blas


def _blas_threads() -> set[int]:
    import scipy.linalg  # noqa: F401  (numpy and scipy load their BLAS on first use)

    return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}


@pytest.fixture(autouse=True)
def two_blas_threads():
    """Two BLAS threads around each test (the session runs with one), so that a limit shows."""
    _blas_threads()
    with threadpool_limits(2, "blas"):
        yield


def test_limit_applies_inside_and_is_restored(monkeypatch):
    before = _blas_threads()
    assert before == {2}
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


def test_numpy_huge_pages_are_off_inside_and_restored(example, monkeypatch):
    """numpy's huge-page request stalls the first touch of a large array where the kernel
    compacts memory for it (1 GB: 6 s against 0.4 s); symrotor's calls and the histories they
    form allocate without it, and the caller's setting comes back."""
    import symrotor.transient.solve as solve_mod
    from symrotor.threads import hugepage_switch, without_hugepages
    from symrotor.transient import Load, response

    switch = hugepage_switch()
    assert switch is not None  # this numpy has it

    def state() -> bool:  # read the setting, leave it as it was
        now = switch(True)
        switch(now)
        return now

    before = state()
    with without_hugepages():
        assert state() is False
    assert state() == before
    res = response(example("ex53_nelson_mcvaugh_cracked.toml"), [Load("step", 13, "v", 1.0)], 0.01, 1e-5, "reduced")
    seen = []
    real_dense = solve_mod.dense
    monkeypatch.setattr(solve_mod, "dense", lambda h: seen.append(state()) or real_dense(h))
    assert res.displacement.shape[0] == len(res.t) and seen == [False]  # formed without it
    assert state() == before
    monkeypatch.setenv("SYMROTOR_HUGEPAGES", "1")  # numpy's own setting kept
    switch(True)
    with without_hugepages():
        assert state() is True
    switch(before)


def _overlapping(pages) -> dict:
    """Thread A enters `without_hugepages`, B enters, A leaves, B leaves: what each saw inside
    (B after A had left)."""
    import threading

    from symrotor.threads import without_hugepages

    a_in, b_in, a_out = threading.Event(), threading.Event(), threading.Event()
    seen = {}

    def a():
        with without_hugepages():
            a_in.set()
            b_in.wait(10)
            seen["a"] = pages()
        a_out.set()

    def b():
        with without_hugepages():
            a_in.wait(10)
            b_in.set()
            a_out.wait(10)
            seen["b"] = pages()

    threads = [threading.Thread(target=f) for f in (a, b)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(20)
    return seen


def test_overlapping_calls_in_two_threads_keep_and_restore_numpy_s_huge_pages():
    """The order A in, B in, A out, B out left the process without huge pages when each call
    saved and restored on its own: now the request is off while either is inside, and the
    process has its own setting back once both have left (either setting)."""
    from symrotor.threads import hugepage_switch, without_hugepages

    switch = hugepage_switch()

    def pages() -> bool:
        now = switch(True)
        switch(now)
        return now

    original = pages()
    for before in (True, False):
        switch(before)
        assert _overlapping(pages) == {"a": False, "b": False} and pages() == before
        with without_hugepages(), without_hugepages():  # nested: restored once, at the outer exit
            assert pages() is False
        assert pages() == before
    switch(original)
