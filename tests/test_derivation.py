"""The symbolic derivation: Nelson (1980) limit, symbolic closed forms, caching, no work at import."""

from __future__ import annotations

import subprocess
import sys

import pytest
import sympy as sp

from symrotor.derive import symbols as S
from symrotor.verify import CHECKS


@pytest.fixture(scope="module")
def derived():
    """The derived element, through the session's cache: derived from scratch on a fresh cache
    (SymPy, 3 s), which the kernel tier checks then read instead of deriving it again; the cache
    tests count the derivations they cause instead of repeating it."""
    from symrotor.derive import element as E

    return E.symbolic_element()


def _counted(monkeypatch, derived) -> list:
    """E.derive replaced by a counter returning `derived`: the calls, one entry each."""
    from symrotor.derive import element as E

    calls: list = []
    monkeypatch.setattr(E, "derive", lambda: calls.append(1) or derived)
    return calls


@pytest.mark.slow  # 18 s of SymPy; `symrotor verify` runs it too, and generate --check ties the kernels to it
def test_uncracked_limit_equals_nelson_symbolically():
    checks = next(fn for fn in CHECKS if fn.__name__ == "_symbolic_uncracked")()
    assert len(checks) == 12
    for c in checks:
        assert c.passed, c.name


def test_cracked_cantilever_tip_deflection_symbolic(derived):
    """One uniform element clamped at the left: the tip flexibility equals the closed form
    exactly, as a rational function of the crack position xi and crack group gam."""
    el = derived
    R = sp.Rational
    vals = {
        S.A[0]: R(3, 7),
        S.A[1]: 0,
        S.A[2]: 0,
        S.I[0]: R(2, 9),
        S.I[1]: 0,
        S.I[2]: 0,
        S.I[3]: 0,
        S.I[4]: 0,
        S.E: 5,
        S.G: 2,
        S.kappa: R(5, 6),
        S.l: R(3, 2),
    }
    EI, kGA, l = 5 * R(2, 9), R(5, 6) * 2 * R(3, 7), R(3, 2)
    vals[S.Phi] = 12 * EI / (kGA * l**2)
    # the tip's 2 x 2 block only (node 1 clamped): cancelling the whole 4 x 4 cost 4 s
    Kt = (el.blocks["Ke_c"] + el.blocks["Ks_c"])[2:, 2:].xreplace(vals).applyfunc(sp.cancel)
    tip = sp.cancel((Kt.inv() * sp.Matrix([1, 0]))[0])
    c = S.gam * l / EI  # gam = c E I / l
    expected = l**3 / (3 * EI) + l / kGA + c * (l - S.xi * l) ** 2
    assert sp.cancel(tip - expected) == 0


def test_stiffness_symmetric_symbolically(derived):
    el = derived
    for key in ("Ke_c", "Ks_c", "Mt_c", "Mr_c"):
        m = el.blocks[key]
        probe = {
            S.Phi: sp.Rational(3, 10),
            S.gam: sp.Rational(2, 7),
            S.xi: sp.Rational(1, 3),
            S.l: 2,
            S.A[0]: 3,
            S.A[1]: -1,
            S.A[2]: sp.Rational(1, 5),
            S.I[0]: 2,
            S.I[1]: -sp.Rational(1, 2),
            S.I[2]: sp.Rational(1, 9),
            S.I[3]: 0,
            S.I[4]: sp.Rational(1, 50),
            S.E: 5,
            S.G: 2,
            S.rho: 7,
            S.kappa: sp.Rational(5, 6),
        }
        exact = m.xreplace(probe)
        assert exact - exact.T == sp.zeros(4, 4), key


def test_import_does_not_derive_or_load_sympy():
    code = "import symrotor, sys; print('sympy' in sys.modules, 'casadi' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_cache_is_keyed_by_source_hash(tmp_path, monkeypatch, derived):
    """A missing or corrupt entry is derived (again), a valid one read back: the derivations
    counted."""
    from symrotor.derive import element as E

    monkeypatch.setenv("SYMROTOR_CACHE", str(tmp_path))
    calls = _counted(monkeypatch, derived)
    first = E.symbolic_element()
    files = list(tmp_path.glob("derive-*.json"))
    assert len(files) == 1 and first.source_hash[:16] in files[0].name and len(calls) == 1
    assert E.symbolic_element().blocks["Ke_c"] == first.blocks["Ke_c"] and len(calls) == 1  # read back
    files[0].write_bytes(b"garbage")  # a corrupt cache entry is re-derived, not trusted
    again = E.symbolic_element()
    assert again.blocks["Ke_c"] == first.blocks["Ke_c"] and len(calls) == 2


def test_cache_is_data_and_round_trips(tmp_path, monkeypatch, derived):
    """The cache holds JSON data: it decodes to exactly the derived matrices, and a forged
    entry (unknown symbol, foreign node type, code) is derived again, never evaluated."""
    import json

    from symrotor.derive import element as E
    from symrotor.derive.codec import CodecError, decode, encode

    monkeypatch.setenv("SYMROTOR_CACHE", str(tmp_path))
    fresh = derived
    calls = _counted(monkeypatch, derived)
    stored = decode(encode(fresh.blocks), E.known_symbols())
    for k in E.BLOCKS:
        assert stored[k] == fresh.blocks[k], k  # structurally identical, not just equal values
    known = E.known_symbols()
    forged = [
        {"format": 1, "nodes": [["s", "__import__('os').system('true')"]], "blocks": {"x": [1, 1, [0]]}},
        {"format": 1, "nodes": [["f", "exp", 0]], "blocks": {"x": [1, 1, [0]]}},
        {"format": 1, "nodes": [["q", 1, 0]], "blocks": {"x": [1, 1, [0]]}},
        {"format": 1, "nodes": [["+", 5]], "blocks": {"x": [1, 1, [0]]}},
        {"format": 2},
    ]
    for doc in forged:
        with pytest.raises(CodecError):
            decode(json.dumps(doc), known)
    E.symbolic_element()
    (path,) = tmp_path.glob("derive-*.json")
    path.write_text(json.dumps(forged[0]))
    assert E.symbolic_element().blocks["Ke_c"] == fresh.blocks["Ke_c"] and len(calls) == 2  # derived, not run
