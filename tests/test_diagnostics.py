"""The crack's signature: Floquet stability against the Jeffcott closed form, orders of the
response under weight (2X only with a crack that turns), orbit and spectrum commands."""

from __future__ import annotations

import json

import numpy as np
import pytest

from symrotor.analysis.modal import modal
from symrotor.model import InputError, Rotor
from symrotor.signals.spectrum import orders
from symrotor.timeperiodic.floquet import floquet
from symrotor.transient import response
from symrotor.verify import ss_shaft


def cracked(frame: str, depth: float = 0.45, **extra) -> Rotor:
    d = ss_shaft(6).to_dict()
    d["crack"] = [{"x": 0.635, "depth": depth, "frame": frame, "model": "open"}]
    d.update(extra)
    return Rotor.from_dict(d)


def plane_frequencies() -> tuple[float, float]:
    f = [m.frequency for m in modal(cracked("inertial"), 0.0).modes if m.whirl != "torsional"]
    return f[0], f[1]


def jeffcott_multiplier(wa: float, wb: float, W: float) -> float:
    """Undamped Jeffcott rotor with unequal stiffnesses (rotating frame: constant coefficients)
    (s^2 + wa^2 - W^2)(s^2 + wb^2 - W^2) + 4 W^2 s^2 = 0; |mu| = exp(max Re s 2 pi / W)."""
    a, b = wa**2 - W**2, wb**2 - W**2
    s = np.roots([1.0, 0.0, a + b + 4 * W**2, 0.0, a * b])
    return float(np.exp(s.real.max() * 2 * np.pi / W))


def test_floquet_matches_the_jeffcott_instability_band():
    """A turning open crack makes the shaft's two bending stiffnesses unequal; undamped, it is
    unstable for spin speeds between the two plane frequencies and neutrally stable outside."""
    wa, wb = plane_frequencies()
    rotor = cracked("rotating")
    gap = wb - wa
    for W in (0.95 * wa, 1.05 * wb):
        res = floquet(rotor, W)
        assert res.stable and abs(res.max_multiplier - 1.0) < 1e-6
    for W in (wa + 0.1 * gap, wb - 0.1 * gap):
        assert not floquet(rotor, W).stable
    mid = 0.5 * (wa + wb)
    assert floquet(rotor, mid).max_multiplier == pytest.approx(jeffcott_multiplier(wa, wb, mid), rel=0.05)


def test_damping_stabilizes_and_nonlinear_laws_are_refused():
    wa, wb = plane_frequencies()
    d = cracked("rotating").to_dict()
    d["support"] = [{"node": 1, "dofs": ["phi"]}]
    d["bearing"] = [{"node": n, "kyy": 1e8, "kzz": 1e8, "cyy": 2e4, "czz": 2e4} for n in (1, 7)]
    res = floquet(Rotor.from_dict(d), 0.5 * wa)  # torsion stays undamped (|mu| = 1); bending decays
    assert res.stable and np.sum(np.abs(res.multipliers) < 0.999) >= 8
    d = cracked("rotating").to_dict()
    d["crack"][0]["model"] = "switch"
    with pytest.raises(InputError, match="nonlinear"):
        floquet(Rotor.from_dict(d), 500.0)


def steady_orders(rotor: Rotor, W: float) -> np.ndarray:
    """Orders 1-3 at node 4 over the last revolutions of a long run (damped start decays)."""
    res = response(rotor, [], 30 * 2 * np.pi / W, 2 * np.pi / W / 64, "full", start="static")
    return orders(res.t, res.series(4, "v"), W, 3, revolutions=10).amplitude


def damped(frame: str, W: float) -> Rotor:
    d = cracked(frame, depth=0.4).to_dict()
    d["speed"] = W
    d["gravity"] = [-9.81, 0.0]
    d["support"] = [{"node": 1, "dofs": ["phi"]}]
    d["bearing"] = [{"node": n, "kyy": 1e9, "kzz": 1e9, "cyy": 3e4, "czz": 3e4} for n in (1, 7)]
    return Rotor.from_dict(d)


def test_weight_gives_2x_only_through_a_turning_crack():
    W = 150.0
    inertial = steady_orders(damped("inertial", W), W)
    turning = steady_orders(damped("rotating", W), W)
    assert inertial.max() < 1e-9 * turning[1]  # LTI under a constant load: no orders at all
    assert turning[1] > 1e-3 * turning.max() and turning[1] > 10 * turning[2]


def test_orders_recover_a_synthetic_signal():
    W = 300.0
    t = np.arange(0, 0.5, 1e-4)
    x = 0.1 + 2.0 * np.cos(W * t + 0.3) + 0.5 * np.cos(2 * W * t - 1.0) + 0.05 * np.cos(3 * W * t + 2.0)
    o = orders(t, x, W)
    np.testing.assert_allclose(o.amplitude, [2.0, 0.5, 0.05], rtol=1e-9)
    np.testing.assert_allclose(np.radians(o.phase_deg), [0.3, -1.0, 2.0], atol=1e-9)
    assert o.mean == pytest.approx(0.1) and o.residual < 1e-9


def test_cli_stability_spectrum_orbit(tmp_path):
    rotor = tmp_path / "r.toml"
    from symrotor.model.schema import dumps

    W = 150.0
    rotor.write_text(dumps(damped("rotating", W)))
    from tests.conftest import run_cli as run

    p = run("stability", str(rotor), "--speeds", "100:200:3", "--json", "--plot", str(tmp_path / "s.png"))
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    assert len(doc["max_floquet_multiplier"]) == 3 and all(doc["stable"])
    csv = tmp_path / "r.csv"
    p = run(
        "response",
        str(rotor),
        "--t-end",
        f"{20 * 2 * np.pi / W}",
        "--dt",
        f"{2 * np.pi / W / 64}",
        "--out",
        str(csv),
        "--start",
        "static",
    )
    assert p.returncode == 0, p.stderr
    p = run("spectrum", str(csv), "--node", "4", "--speed", str(W), "--json", "--plot", str(tmp_path / "f.png"))
    assert p.returncode == 0, p.stderr
    assert [o["order"] for o in json.loads(p.stdout)["orders"]] == [1, 2, 3]
    p = run("orbit", str(csv), "--node", "4", "--speed", str(W), "--plot", str(tmp_path / "o.png"))
    assert p.returncode == 0 and (tmp_path / "o.png").stat().st_size > 5000
    # the CSV records its speed: spectrum and orbit read it when --speed is not given
    assert f"# symrotor: speed = {W:.17g}" in csv.read_text().splitlines()[0]
    given = run("spectrum", str(csv), "--node", "4", "--speed", str(W), "--json")
    recorded = run("spectrum", str(csv), "--node", "4", "--json")
    assert recorded.returncode == 0 and json.loads(recorded.stdout) == json.loads(given.stdout)
    marks = [
        json.loads(run("orbit", str(csv), "--node", "4", *a, "--json").stdout)["marks"]
        for a in ([], ["--speed", str(W)])
    ]
    assert marks[0] == marks[1] > 0
    bare = tmp_path / "bare.csv"
    bare.write_text("\n".join(line for line in csv.read_text().splitlines() if not line.startswith("#")) + "\n")
    p = run("spectrum", str(bare), "--node", "4")
    assert p.returncode == 2 and "records no speed" in p.stderr
    p = run("spectrum", str(csv), "--node", "99", "--speed", str(W))
    assert p.returncode == 2 and "n99_v" in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_orbit_axes_are_in_a_unit_with_short_ticks():
    """A 3 µm orbit about a 1 mm sag is drawn in µm without an offset (long metre tick labels
    collided), a 5 m one in mm."""
    from symrotor.plots import orbit_figure

    t = np.linspace(0.0, 2 * np.pi, 100)
    ax = orbit_figure(-1e-3 + 3e-6 * np.cos(t), 3e-6 * np.sin(t), np.array([0])).axes[0]
    assert ax.get_xlabel() == "v [µm]" and ax.get_ylabel() == "w [µm]"
    ax.figure.canvas.draw()
    assert all(len(t.get_text()) <= 7 for t in ax.get_xticklabels())
    assert orbit_figure(5 * np.cos(t), 5 * np.sin(t), np.array([])).axes[0].get_xlabel() == "v [mm]"
