"""Every example rotor file, asserted on its key numbers."""

from __future__ import annotations

import pytest

from symrotor.analysis.modal import modal
from symrotor.analysis.static import static


def lateral(res):
    return [m for m in res.modes if m.whirl != "torsional"]


def test_ex51(example):
    m = lateral(modal(example("ex51_uniform_ss.toml")))
    # 6 elements: first pair within 0.02 % of the Timoshenko value 792.50 rad/s at rest, split by 400 rad/s
    assert m[0].frequency == pytest.approx(791.0, rel=1e-3) and m[1].frequency == pytest.approx(794.1, rel=1e-3)
    assert (m[0].whirl, m[1].whirl) == ("backward", "forward")


@pytest.mark.parametrize("name,f1", [("ex52_cantilever_uncracked.toml", 1406.9), ("ex52_cantilever_cracked.toml", 1037.2)])
def test_ex52_cantilever(example, name, f1):
    m = lateral(modal(example(name)))
    assert m[0].frequency == pytest.approx(f1, rel=1e-3)


def test_crack_lowers_frequencies_and_raises_deflection(example):
    for a, b in (("ex52_cantilever_cracked.toml", "ex52_cantilever_uncracked.toml"), ("ex52_ss_cracked.toml", "ex52_ss_uncracked.toml"),
                 ("ex53_nelson_mcvaugh_cracked.toml", "ex53_nelson_mcvaugh_uncracked.toml")):  # fmt: skip
        fa = lateral(modal(example(a)))[0].frequency
        fb = lateral(modal(example(b)))[0].frequency
        assert fa < fb
    ua = static(example("ex52_ss_cracked.toml"), [(5, "v", 1.0)]).displacement[4, 0]
    ub = static(example("ex52_ss_uncracked.toml"), [(5, "v", 1.0)]).displacement[4, 0]
    assert ua > 1.2 * ub


def test_ex53_matches_ross_first_modes(example):
    m = lateral(modal(example("ex53_nelson_mcvaugh_uncracked.toml")))
    assert m[0].frequency == pytest.approx(1437.05, rel=1e-4)  # ROSS 3.1.0: see tests/data
    assert m[0].log_dec == pytest.approx(0.1736, rel=2e-3)


def test_readme_example_runs():
    import re

    from tests.conftest import ROOT

    code = re.search(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S).group(1)
    import os

    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        exec(compile(code, "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
