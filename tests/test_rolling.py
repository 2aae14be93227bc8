"""Ball and roller bearings from their rolling elements (symrotor/model/rolling.py): Friswell's
formulas by hand, ROSS 3.1.0's BallBearingElement and RollerBearingElement (recorded), and a
ROSS rotor on them converted both ways with ROSS's frequencies."""

from __future__ import annotations

import json
import math
import tomllib
import warnings

import numpy as np
import pytest

import symrotor
from symrotor.model import Bearing, InputError, Rotor, dumps
from symrotor.model.rolling import RollingBearing
from symrotor.model.ross import read_ross_file, to_ross_data, write_ross_text
from tests.conftest import DATA

# ROSS 3.1.0, recorded: BallBearingElement(n_balls=10, d_balls=0.03, fs=500, alpha=pi/6) and
# RollerBearingElement(n_rollers=14, l_rollers=0.015, fs=2000, alpha=0): (kxx, kyy), kyy along the load
ROSS_BALL_10 = (65717521.94402183, 117091353.12966026)
ROSS_ROLLER_14 = (568216078.1990299, 798897825.2358942)


def _rotor(bearing: dict, gravity=(0.0, -9.81)) -> Rotor:
    return Rotor.from_dict(
        {
            "gravity": list(gravity),
            "materials": {"steel": {"E": 2.11e11, "G": 8.12e10, "rho": 7810.0}},
            "shaft": [{"length": 1.0, "outer_diameter": 0.05, "material": "steel", "n_elements": 4}],
            "bearing": [{"node": 1, **bearing}, {"node": 5, "kyy": 1e8, "kzz": 1e8}],
        }
    )


def test_the_stiffness_is_friswell_s_formula_and_ross_s_between_its_table():
    """k_load = 13e6 n^(2/3) d^(1/3) F^(1/3) cos(a)^(5/3) for balls, 1e9 n^0.9 l^0.8 F^0.1 cos(a)^1.9
    for rollers, by hand; across the load 0.46 / 0.64 / 0.73 (balls) of it at 8 / 12 / 16, and on
    the parabola through them between (ROSS's values at 10 balls and 14 rollers, to 1e-14)."""
    along, across = RollingBearing("ball", 8, 0.03, 500.0, 30.0).stiffness()
    hand = 13e6 * 8 ** (2 / 3) * 0.03 ** (1 / 3) * 500.0 ** (1 / 3) * math.cos(math.pi / 6) ** (5 / 3)
    assert along == pytest.approx(hand, rel=1e-14) and across == pytest.approx(0.46 * hand, rel=1e-14)
    along, across = RollingBearing("roller", 16, 0.02, 800.0, 0.0).stiffness()
    hand = 1e9 * 16**0.9 * 0.02**0.8 * 800.0**0.1
    assert along == pytest.approx(hand, rel=1e-14) and across == pytest.approx(0.74 * hand, rel=1e-14)
    ball = RollingBearing("ball", 10, 0.03, 500.0, 30.0).stiffness()
    # the parabola through (8, .46), (12, .64), (16, .73) at 10, by Lagrange
    ratio = 0.46 * (-2) * (-6) / ((-4) * (-8)) + 0.64 * 2 * (-6) / (4 * (-4)) + 0.73 * 2 * (-2) / (8 * 4)
    assert ball[1] / ball[0] == pytest.approx(ratio, rel=1e-14)
    roller = RollingBearing("roller", 14, 0.015, 2000.0, 0.0).stiffness()
    for ours, ross in ((ball, ROSS_BALL_10), (roller, ROSS_ROLLER_14)):
        assert ours[0] == pytest.approx(ross[1], rel=1e-14) and ours[1] == pytest.approx(ross[0], rel=1e-14)


def test_the_coefficients_lie_along_the_load_and_damping_scales_them():
    """In (Y, Z): k_load along the load (gravity's direction unless given), k_across a quarter
    turn on, nothing coupled in the load frame; c = damping x k."""
    spec = {"kind": "ball", "count": 12, "size": 0.02, "load": 900.0, "contact_angle": 15.0, "damping": 2e-5}
    along, across = RollingBearing("ball", 12, 0.02, 900.0, 15.0).stiffness()
    b = _rotor({"rolling": spec}).bearing[0]
    assert (b.kyy, b.kzz, b.kyz, b.kzy) == pytest.approx((across, along, 0.0, 0.0), rel=1e-14, abs=1e-6)
    assert (b.cyy, b.czz) == pytest.approx((2e-5 * across, 2e-5 * along), rel=1e-14)
    b = _rotor({"rolling": spec}, gravity=(-9.81, 0.0)).bearing[0]
    assert (b.kyy, b.kzz) == pytest.approx((along, across), rel=1e-14)
    b = _rotor({"rolling": spec | {"direction": [1.0, 1.0]}}).bearing[0]
    K = np.array([[b.kyy, b.kyz], [b.kzy, b.kzz]])
    u = np.array([1.0, 1.0]) / np.sqrt(2)
    assert u @ K @ u == pytest.approx(along, rel=1e-13) and np.allclose(K, K.T, rtol=0, atol=1e-6)
    assert np.linalg.eigvalsh(K) == pytest.approx([across, along], rel=1e-13)


def test_a_rolling_bearing_built_in_python_and_written_keeps_its_form():
    """Bearing(rolling=...) in Python gets its coefficients computed, as from a file; the file
    form is the rolling table, and reading it back gives the same rotor."""
    from dataclasses import replace

    python = replace(_rotor({"kyy": 1.0}), bearing=(Bearing(1, rolling=RollingBearing("roller", 8, 0.01, 300.0)),))
    along, across = RollingBearing("roller", 8, 0.01, 300.0).stiffness()
    assert (python.bearing[0].kyy, python.bearing[0].kzz) == pytest.approx((across, along), rel=1e-14)
    text = dumps(python)
    assert "[bearing.rolling]" in text and "kzz" not in tomllib.loads(text)["bearing"][0]
    assert Rotor.from_dict(tomllib.loads(text)).bearing == python.bearing


def test_a_ross_rotor_on_ball_and_roller_bearings_converts_with_ross_s_frequencies():
    """ROSS's saved rotor on a BallBearingElement and a RollerBearingElement reads as two rolling
    bearings with the coefficients ROSS saved (1e-12), and gives ROSS's damped frequencies at 0
    and 500 rad/s (recorded) to 1e-9; written back it is ROSS's two classes with their geometry."""
    rotor = read_ross_file(DATA / "ross_rolling_rotor.toml")
    saved = tomllib.loads((DATA / "ross_rolling_rotor.toml").read_text())
    ross = {k.split("_")[0]: v for k, v in saved.items() if "Bearing" in k}
    for b, (cls, kind) in zip(
        rotor.bearing, (("BallBearingElement", "ball"), ("RollerBearingElement", "roller")), strict=True
    ):
        assert b.rolling is not None and b.rolling.kind == kind
        assert (b.kyy, b.kzz) == pytest.approx((ross[cls]["kxx"][0], ross[cls]["kyy"][0]), rel=1e-12)
        assert (b.cyy, b.czz) == pytest.approx((ross[cls]["cxx"][0], ross[cls]["cyy"][0]), rel=1e-12)
    ref = json.loads((DATA / "ross_rolling.json").read_text())
    for speed, freqs in zip(ref["speeds"], ref["frequencies"], strict=True):
        ours = [m.frequency for m in symrotor.modal(rotor, speed=speed, n_modes=8).modes if m.whirl != "torsional"]
        assert ours[:6] == pytest.approx(freqs, rel=1e-9)
    back = to_ross_data(rotor)
    assert back["BallBearingElement_0"]["n_balls"] == 8 and back["RollerBearingElement_1"]["l_rollers"] == 0.02
    assert back["BallBearingElement_0"]["alpha"] == pytest.approx(math.pi / 6, rel=1e-15)
    again = tomllib.loads(write_ross_text(rotor))
    assert {k.split("_")[0] for k in again if "Bearing" in k} == {"BallBearingElement", "RollerBearingElement"}


def test_a_ross_ball_bearing_outside_the_table_keeps_its_saved_coefficients_and_says_so(tmp_path):
    text = (DATA / "ross_rolling_rotor.toml").read_text().replace("n_balls = 8", "n_balls = 24")
    path = tmp_path / "r.toml"
    path.write_text(text)
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        rotor = read_ross_file(path)
    assert rotor.bearing[0].rolling is None and rotor.bearing[0].kyy == pytest.approx(46416883.847697675)
    assert any("outside the 8-16" in str(w.message) for w in said)


@pytest.mark.parametrize(
    ("change", "key", "problem"),
    [
        ({"count": 20}, "bearing[0].rolling.count", "tabulated for 8 to 16 balls"),
        ({"kind": "needle"}, "bearing[0].rolling.kind", "expected one of ball, roller"),
        ({"contact_angle": 75.0}, "bearing[0].rolling.contact_angle", "expected [0, 60) degrees"),
        ({"load": -5.0}, "bearing[0].rolling.load", ""),
        ({"count": 8.5}, "bearing[0].rolling.count", "expected an integer"),
        ({"sizes": 0.01}, "bearing[0].rolling.sizes", "unknown key (did you mean 'size'?)"),
    ],
)
def test_a_bad_rolling_bearing_is_named(change, key, problem):
    spec = {"kind": "ball", "count": 8, "size": 0.03, "load": 500.0} | change
    with pytest.raises(InputError) as info:
        _rotor({"rolling": spec})
    assert info.value.key == key and problem in info.value.problem, str(info.value)


def test_coefficients_beside_a_rolling_bearing_are_refused():
    with pytest.raises(InputError, match="give one or the other"):
        _rotor({"rolling": {"kind": "ball", "count": 8, "size": 0.03, "load": 500.0}, "kyy": 1e7})
