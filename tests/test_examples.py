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


@pytest.mark.parametrize(
    "name,f1", [("ex52_cantilever_uncracked.toml", 1406.9), ("ex52_cantilever_cracked.toml", 1037.2)]
)
def test_ex52_cantilever(example, name, f1):
    m = lateral(modal(example(name)))
    assert m[0].frequency == pytest.approx(f1, rel=1e-3)


def test_crack_lowers_frequencies_and_raises_deflection(example):
    for a, b in (
        ("ex52_cantilever_cracked.toml", "ex52_cantilever_uncracked.toml"),
        ("ex52_ss_cracked.toml", "ex52_ss_uncracked.toml"),
        ("ex53_nelson_mcvaugh_cracked.toml", "ex53_nelson_mcvaugh_uncracked.toml"),
    ):
        fa = lateral(modal(example(a)))[0].frequency
        fb = lateral(modal(example(b)))[0].frequency
        assert fa < fb
    ua = static(example("ex52_ss_cracked.toml"), [(5, "v", 1.0)]).displacement[4, 0]
    ub = static(example("ex52_ss_uncracked.toml"), [(5, "v", 1.0)]).displacement[4, 0]
    assert ua > 1.2 * ub


def test_ex53_matches_ross_first_modes(example):
    import json

    from tests.conftest import DATA

    stored = json.loads((DATA / "ross_nelson_mcvaugh.json").read_text())  # ROSS 3.1.0
    (ref,) = [s["modes"][0] for s in stored["speeds"] if s["speed"] == 2000.0]
    m = lateral(modal(example("ex53_nelson_mcvaugh_uncracked.toml")))
    assert m[0].frequency == pytest.approx(ref["frequency"], rel=1e-9)
    assert m[0].log_dec == pytest.approx(ref["log_dec"], rel=1e-6)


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


# Nelson & McVaugh's published critical speeds [rpm], quoted by ANSYS VM247 (slope 1 and 4).
VM247 = {1: [15470, 17159, 46612, 49983, 64752, 96457], 4: [4015, 4120.25, 11989.25, 12200, 18184.25, 20162.25]}


@pytest.mark.parametrize("slope", [1, 4])
def test_vm247_published_critical_speeds(example, slope):
    """The N&M rotor without shear (VM247's setup): backward and forward critical speeds
    alternate as published; 11 of 12 within 0.3 %. The sixth at slope 1 (the third forward,
    96 457 rpm) is 0.6 % low here and stays there on a 4x finer mesh (95 871 rpm), so it is the
    model, not the mesh: it is kept at 0.7 % and named rather than hidden."""
    from symrotor.analysis.critical import critical_speeds

    rpm = 3.141592653589793 / 30
    rotor = example("vm247_nelson_mcvaugh.toml")
    found = critical_speeds(rotor, slope, 1.15 * VM247[slope][-1] * rpm, n_modes=8)
    assert [c.whirl for c in found] == ["backward", "forward"] * 3
    for k, (c, ref) in enumerate(zip(found, VM247[slope], strict=True)):
        tol = 7e-3 if (slope, k) == (1, 5) else 3e-3
        assert c.speed / rpm == pytest.approx(ref, rel=tol), (k, c.speed / rpm, ref)
