"""Side by side with ROSS 3.1.0 `run_crack` (Mayes breathing, unbalance, weight): the stored
reference of benchmarks/ross_crack.py on tests/data/crack_jeffcott.toml.

The two crack elements differ (docs/diagnostics.md): ROSS softens only the translational
stiffness of a clamped-guided element, which makes its open crack far more flexible than the
crack-spring hinge at the same depth, and keeps only the diagonal of the rotated crack
stiffness. So the comparison uses ROSS's depth with the same open-crack static flexibility,
and checks the response along the weight, where both models must agree."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from symrotor import modal
from symrotor.analysis.static import static
from symrotor.model import Rotor
from symrotor.timeperiodic.steady_state import periodic, periodic_state

DATA = Path(__file__).parent / "data"
REF = json.loads((DATA / "ross_crack_jeffcott.json").read_text())
CHECKED = (104.0, 108.0, 110.0, 112.0, 116.0, 150.0)  # rad/s: through the 2X resonance, and above it
ROWS = [row for row in REF["rows"] if min(abs(row["speed"] - w) for w in CHECKED) < 1e-9]
DEPTH = 0.3  # symrotor's crack; ROSS's of equal open-crack flexibility is REF["crack"]["depth"]
NODE = REF["probe_node"]


def _rotor(crack: dict | None = None) -> Rotor:
    """The rotor in symrotor's axes: ROSS (x, y) = (-w, v) keeps the spin's sense, so ROSS's
    weight along -y is gravity along -v, its unbalance phase is ours + 90 deg, and its Mayes
    crack (closed at shaft angle 0, weak direction n = (-sin, cos) in (x, y)) is a rotating
    cosine-law crack at 180 deg."""
    d = tomllib.loads((DATA / "crack_jeffcott.toml").read_text())
    d["gravity"] = list(reversed(REF["gravity"]))
    d["disk"][0]["phase"] = d["disk"][0].get("phase", 0.0) - 90.0
    x = 0.4 - 1e-9  # ROSS: the right node of its shaft element 7, the middle node
    d["crack"] = [] if crack is None else [{"x": x, "depth": DEPTH, **crack}]
    return Rotor.from_dict(d)


def _sag(rotor: Rotor) -> float:
    return float(static(rotor, []).displacement[NODE - 1, 0])


def test_weight_sag_matches_ross_and_the_equivalent_depth():
    ref = REF["static_sag_y"]
    base = _sag(_rotor())
    assert base == pytest.approx(ref["uncracked"], rel=1e-9)
    ours = _sag(_rotor({"angle": 0.0})) / base - 1  # open, weak direction along the weight
    ross_equal = ref["open_crack"][f"{REF['crack']['depth']:g}"] / ref["uncracked"] - 1
    assert ross_equal == pytest.approx(ours, rel=0.08)  # 5.2 % against 4.9 %: ROSS's table steps 0.005 in a/D
    ross_same_depth = ref["open_crack"][f"{DEPTH:g}"] / ref["uncracked"] - 1
    assert ross_same_depth > 10 * ours  # ROSS's element at the same depth (docs/diagnostics.md)


@pytest.fixture(scope="module", params=["hb", pytest.param("shooting", marks=pytest.mark.slow)])
def states(request):
    """The steady states at ROSS's speeds by harmonic balance (0.6 s; shooting, 34 s, gives the
    same states to its tolerance: test_periodic.py, and here under -m slow)."""
    rotor = _rotor({"angle": 180.0, "frame": "rotating", "model": "cosine"})
    if request.param == "shooting":
        return [periodic_state(rotor, row["speed"]) for row in ROWS]
    speeds = np.array([row["speed"] for row in ROWS])
    return periodic(rotor, speeds, NODE, n_orders=3, method="hb", stability=False).states


def test_harmonics_along_the_weight_match_ross(states):
    """1X and 2X along the weight within 5 % of ROSS at every speed, through the 2X resonance
    at half the first critical speed and at 150 rad/s."""
    for row, s in zip(ROWS, states, strict=True):
        for k in (1, 2):
            assert abs(s.harmonic(NODE, "v", k)) == pytest.approx(row["y"][str(k)][0], rel=0.05), (row["speed"], k)


def test_the_2x_resonance_is_at_half_the_first_critical_speed(states):
    speeds = np.array([row["speed"] for row in ROWS])
    ours = np.array([abs(s.harmonic(NODE, "v", 2)) for s in states])
    ross = np.array([row["y"]["2"][0] for row in ROWS])
    assert np.argmax(ours) == np.argmax(ross) and np.argmax([row["y"]["2"][0] for row in REF["rows"]]) == 5
    f1 = min(m.frequency for m in modal(_rotor(), speeds[np.argmax(ours)], 6).modes if m.frequency > 50)
    assert abs(speeds[np.argmax(ours)] - f1 / 2) <= 2.0  # the reference's speed step


def test_across_the_weight_ross_keeps_no_crack_coupling(states):
    """The rotated crack stiffness couples the planes: symrotor's 2X across the weight is of the
    order of the 2X along it; ROSS keeps only the diagonal, so its 2X across is 1000x smaller."""
    for row, s in zip(ROWS, states, strict=True):
        assert abs(s.harmonic(NODE, "w", 2)) > 0.5 * abs(s.harmonic(NODE, "v", 2))
        assert row["x"]["2"][0] < 1e-2 * row["y"]["2"][0]
