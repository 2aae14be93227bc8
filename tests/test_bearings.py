"""Bearings with speed-dependent coefficients: linear interpolation in speed, checked in every
analysis against the same rotor with constant bearings set by hand to the interpolated values
(and the dense complex solve for the unbalance response)."""

from __future__ import annotations

import json
import os
import subprocess
import tomllib
import warnings

import numpy as np
import pytest

from symrotor.analysis.campbell import campbell
from symrotor.analysis.harmonic import unbalance_response
from symrotor.analysis.modal import modal
from symrotor.assembly import assemble_system, dof_index
from symrotor.model import InputError, Rotor, dumps
from tests.conftest import DATA, EXAMPLES, ROOT

# The table rotor's cross-coupled bearings make some modes unstable (negative log dec, as ROSS
# finds them too): the analyses say so, as they must; these tests check the numbers.
pytestmark = pytest.mark.filterwarnings("ignore:.*unstable at:UserWarning")

UNB = EXAMPLES / "ex53_nelson_mcvaugh_unbalance.toml"
SPEEDS = [0.0, 1000.0, 2500.0, 4000.0]
KYY = [1.0e7, 2.0e7, 3.5e7, 6.0e7]
KYZ = [0.0, -2.0e6, -8.0e6, -1.5e7]
CZZ = [500.0, 800.0, 1200.0, 1500.0]


def table_rotor() -> Rotor:
    d = tomllib.loads(UNB.read_text())
    for b in d["bearing"]:
        b.update(speeds=SPEEDS, kyy=KYY, kzz=[1.2 * k for k in KYY], kyz=KYZ, czz=CZZ, cyy=700.0)
    return Rotor.from_dict(d, "table")


def by_hand(speed: float) -> Rotor:
    """The same rotor with constant bearings: each coefficient interpolated with np.interp."""
    d = tomllib.loads(UNB.read_text())
    for b in d["bearing"]:
        b.update(
            kyy=np.interp(speed, SPEEDS, KYY),
            kzz=1.2 * np.interp(speed, SPEEDS, KYY),
            kyz=np.interp(speed, SPEEDS, KYZ),
            czz=np.interp(speed, SPEEDS, CZZ),
            cyy=700.0,
        )
    return Rotor.from_dict(d, "hand")


@pytest.mark.parametrize("speed", [0.0, 700.0, 2500.0, 3100.0])
def test_modal_uses_the_coefficients_at_its_speed(speed):
    got, want = modal(table_rotor(), speed, 8).modes, modal(by_hand(speed), speed, 8).modes
    for a, b in zip(got, want, strict=True):
        assert a.frequency == pytest.approx(b.frequency, rel=1e-10)
        assert a.log_dec == pytest.approx(b.log_dec, rel=1e-8, abs=1e-10)


def test_campbell_tracks_the_coefficients_over_speed():
    speeds = np.array([300.0, 1800.0, 3300.0])
    cb = campbell(table_rotor(), speeds, n_modes=4)
    for i, w in enumerate(speeds):
        ref = sorted(m.frequency for m in modal(by_hand(w), w, 8).modes)
        for f in cb.frequencies[i]:
            assert min(abs(f - r) for r in ref) < 1e-9 * f


def test_unbalance_response_is_the_complex_solve_with_coefficients_at_each_speed():
    rotor = table_rotor()
    speeds = np.array([600.0, 2000.0, 3700.0])
    res = unbalance_response(rotor, speeds, nodes=[5])
    disk = rotor.disk[0]
    for i, W in enumerate(speeds):
        s = assemble_system(by_hand(W))
        M, G, K, C = (m.toarray() for m in (s.M, s.G, s.K, s.C))
        Z = K - W**2 * M + 1j * W * (C + W * G)
        F = np.zeros(len(M), complex)
        F[dof_index(disk.node, "v")] = disk.unbalance * W**2
        F[dof_index(disk.node, "w")] = -1j * disk.unbalance * W**2
        X = np.zeros(len(M), complex)
        X[s.free] = np.linalg.solve(Z[np.ix_(s.free, s.free)], F[s.free])
        want = X[dof_index(5, "v") : dof_index(5, "v") + 5]
        np.testing.assert_allclose(res.X[i, 0], want, rtol=1e-9, atol=1e-12 * np.abs(want).max())


def test_outside_the_table_the_end_values_are_held_with_a_warning():
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        got = modal(table_rotor(), 5000.0, 4).modes
    messages = {str(w.message) for w in seen if "unstable at" not in str(w.message)}
    assert messages == {
        "table: bearings at nodes 11, 15: speeds outside their tables use the end coefficients (no extrapolation)"
    }, messages
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        modal(table_rotor(), 3000.0, 4)  # inside: no warning, though the file's speed is the same
    assert not seen
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        want = modal(by_hand(4000.0), 5000.0, 4).modes
    assert [m.frequency for m in got] == pytest.approx([m.frequency for m in want], rel=1e-10)


def test_tables_round_trip_and_constant_bearings_keep_their_form():
    r = table_rotor()
    again = Rotor.from_dict(tomllib.loads(dumps(r)))
    assert again.bearing == r.bearing
    assert "speeds" not in dumps(by_hand(100.0))


@pytest.mark.parametrize(
    "change,key,problem",
    [
        ({"speeds": [0.0, 10.0, 5.0], "kyy": [1.0, 2.0, 3.0]}, "bearing[0].speeds", "strictly increasing"),
        ({"speeds": [0.0, 10.0], "kyy": [1.0, 2.0, 3.0]}, "bearing[0].kyy", "expected 2 values (one per speed), got 3"),
        ({"kyy": [1.0, 2.0]}, "bearing[0].kyy", "needs the bearing's speeds"),
        ({"speeds": [100.0]}, "bearing[0].speeds", "at least 2 speeds"),
        ({"speeds": [0.0, 10.0], "czz": [1.0, -2.0]}, "bearing[0].czz", "direct coefficient must be >= 0"),
        ({"speeds": [0.0, 10.0], "kyz": [1.0, "x"]}, "bearing[0].kyz[1]", "expected a number"),
    ],
)
def test_bad_tables_are_named(change, key, problem):
    d = tomllib.loads(UNB.read_text())
    d["bearing"][0].update(change)
    with pytest.raises(InputError) as err:
        Rotor.from_dict(d, "bad.toml")
    assert err.value.key == key and problem in str(err.value)


def _compare_with_ross(result: dict) -> None:
    for s in result["speeds"]:
        ours = modal(table_rotor(), s["speed"], 12).modes
        for ref in s["modes"][:6]:
            m = min(ours, key=lambda m: abs(m.frequency - ref["frequency"]))
            assert m.frequency == pytest.approx(ref["frequency"], rel=1e-10)
            assert m.log_dec == pytest.approx(ref["log_dec"], rel=1e-7, abs=1e-9)


def test_speed_tables_agree_with_ross_stored():
    """ROSS 3.1.0's BearingElement(speed=..., interpolation="linear") on the same rotor
    (benchmarks/ross_reference.py), at speeds between the table's knots."""
    _compare_with_ross(json.loads((DATA / "ross_bearing_table.json").read_text()))


ROSS_PY = os.environ.get("ROSS_PYTHON", "")


@pytest.mark.skipif(
    not (ROSS_PY and os.path.exists(ROSS_PY)), reason="set ROSS_PYTHON to an interpreter with ross-rotordynamics 3.1.0"
)
def test_speed_tables_agree_with_ross_live(tmp_path):
    path, out = tmp_path / "table.toml", tmp_path / "ross.json"
    path.write_text(dumps(table_rotor()))
    subprocess.run(
        [ROSS_PY, str(ROOT / "benchmarks" / "ross_reference.py"), str(path), "--speeds", "700,3100", "--out", str(out)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    _compare_with_ross(json.loads(out.read_text()))


def test_response_and_static_use_the_coefficients_at_their_speed():
    from dataclasses import replace

    from symrotor.analysis.static import static
    from symrotor.transient import response
    from symrotor.transient.forcing import parse_load

    rotor = table_rotor()
    loads = [parse_load("step:5:v:100", rotor)]
    a = response(rotor, loads, 0.004, 1e-4, "full", speed=3000.0)
    b = response(replace(by_hand(3000.0), speed=3000.0), loads, 0.004, 1e-4, "full")
    np.testing.assert_allclose(a.series(5, "v"), b.series(5, "v"), rtol=0, atol=1e-10 * np.abs(b.series(5, "v")).max())
    sa = static(replace(rotor, speed=900.0), [(5, "v", 100.0)]).displacement
    sb = static(by_hand(900.0), [(5, "v", 100.0)]).displacement
    np.testing.assert_allclose(sa, sb, rtol=1e-12, atol=0)


def _pchip_rotor() -> Rotor:
    from dataclasses import replace

    r = table_rotor()
    return replace(r, bearing=tuple(replace(b, interpolation="pchip") for b in r.bearing))


def test_pchip_tables_agree_with_ross_stored():
    """ROSS 3.1.0's BearingElement(speed=..., interpolation="pchip") (its default) on the table
    rotor: the frequencies and log decrements at 700, 2500 and 3100 rad/s to 1e-9 (ROSS's linear
    run differs by up to 1.3 % at 3100 rad/s, so the interpolation is what is compared)."""
    result = json.loads((DATA / "ross_bearing_table_pchip.json").read_text())
    rotor = _pchip_rotor()
    for s in result["speeds"]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the table rotor is unstable at 700 rad/s: said, known
            ours = modal(rotor, s["speed"], 12).modes
        for ref in s["modes"][:6]:
            m = min(ours, key=lambda m: abs(m.frequency - ref["frequency"]))
            assert m.frequency == pytest.approx(ref["frequency"], rel=1e-9)
            assert m.log_dec == pytest.approx(ref["log_dec"], rel=1e-7, abs=1e-9)


def test_pchip_interpolation_round_trips_and_is_checked():
    from symrotor.model.schema import parse

    rotor = _pchip_rotor()
    assert 'interpolation = "pchip"' in dumps(rotor) and parse(tomllib.loads(dumps(rotor))) == rotor
    assert "interpolation" not in dumps(table_rotor())
    d = tomllib.loads(dumps(rotor))
    d["bearing"][0]["interpolation"] = "cubic"
    with pytest.raises(InputError, match=r"bearing\[0\].interpolation: expected one of linear, pchip"):
        parse(d)


def test_a_time_varying_run_follows_a_pchip_table_on_sub_knots():
    """A run-up's bearings are hat functions of the spin speed over knots: a PCHIP table is
    given PCHIP_KNOTS sub-knots per interval, exact at each, within 1e-3 of the curve between
    (2.3e-4 of the range here: said, as it is over 1e-4)."""
    from symrotor.transient.varying_system import PCHIP_KNOTS, bearing_knots

    rotor = _pchip_rotor()
    with pytest.warns(UserWarning, match=r"16 sub-knots per interval .* up to 0.00023 of a coefficient's range"):
        knots = bearing_knots(rotor.bearing, rotor.source)
    assert len(knots) == 3 * PCHIP_KNOTS + 1 and knots[0] == 0.0 and knots[-1] == 4000.0
    b = rotor.bearing[0]
    mids = 0.5 * (knots[:-1] + knots[1:])
    between = np.array([0.5 * (b.at(a).kyy + b.at(c).kyy) for a, c in zip(knots[:-1], knots[1:], strict=True)])
    exact = np.array([b.at(m).kyy for m in mids])
    assert np.abs(between - exact).max() < 1e-3 * np.ptp(b.kyy)
    assert len(bearing_knots(table_rotor().bearing, "")) == len(SPEEDS)  # linear tables: their own speeds
