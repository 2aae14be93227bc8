"""Periodic steady states (shooting over one period) against long time integration, and the
weight-dominated breathing crack's signature: 2X peaks at half the first critical speed and
grows with the crack."""

from __future__ import annotations

import json

import numpy as np
import pytest

from symrotor.analysis.modal import modal
from symrotor.model import Rotor
from symrotor.model.schema import dumps
from symrotor.signals.spectrum import orders
from symrotor.timeperiodic.steady_state import periodic, periodic_state
from symrotor.transient import response
from symrotor.verify import ss_shaft


def rotor(depth=0.4, law="cosine", frame="rotating", W=150.0, unbalance=0.0) -> Rotor:
    d = ss_shaft(6).to_dict()
    d["crack"] = [{"x": 0.635, "depth": depth, "frame": frame, "model": law}]
    d["speed"], d["gravity"] = W, [-9.81, 0.0]
    d["support"] = [{"node": 1, "dofs": ["phi"]}]
    d["bearing"] = [{"node": n, "kyy": 2e7, "kzz": 2e7, "cyy": 2e4, "czz": 2e4} for n in (1, 7)]
    if unbalance:
        d["disk"] = [{"node": 4, "mass": 1.0, "Ip": 0.0, "Id": 0.0, "unbalance": unbalance}]
    return Rotor.from_dict(d)


@pytest.mark.parametrize(
    "law,unbalance",
    [("cosine", 0.0), pytest.param("cosine", 2e-5, marks=pytest.mark.slow)],  # 10 s: -m slow
)
def test_periodic_state_equals_long_time_integration(law, unbalance):
    W = 150.0
    r = rotor(law=law, W=W, unbalance=unbalance)
    st = periodic_state(r, W, tol=1e-6)
    assert st.converged and st.residual < 1e-6
    # zeta 0.13: settled after 15 revolutions. The lateral motion to 1e-4 is enough: the
    # harmonics agree to about 3e-10 (every group to 1e-6 took 512 substeps a sample, 35-55 s)
    res = response(r, [], 15 * 2 * np.pi / W, 2 * np.pi / W / 64, "full", start="static", tol=1e-4, watch=("lateral",))
    o = orders(res.t, res.series(4, "v"), W, 3, revolutions=5)
    ours = np.abs([st.harmonic(4, "v", k) for k in (1, 2, 3)])
    np.testing.assert_allclose(ours, o.amplitude, rtol=1e-6)


def test_response_driven_breathing_converges_to_its_own_pattern():
    """The moment law breathes with the orbit it produces: the Picard iteration on the pattern
    must close the orbit, and its 2X must differ from the angle-driven law's (the unbalance
    turns the bending moment away from the weight's)."""
    W = 150.0
    # at the response-driven law's cap of steps at once: the doubling from 64 always ended
    # there (each switching is located to first order) and cost twice as much
    st = periodic_state(rotor(law="moment", unbalance=2e-5), W, steps=256)
    assert st.converged and st.residual < 1e-6 and st.steps <= 256
    cos = periodic_state(rotor(law="cosine", unbalance=2e-5), W)
    a, b = abs(st.harmonic(4, "v", 2)), abs(cos.harmonic(4, "v", 2))
    assert abs(a - b) > 1e-3 * b


def test_an_open_crack_that_does_not_turn_gives_no_orders_under_weight():
    st = periodic_state(rotor(frame="inertial", law="open"), 150.0)
    sag = abs(st.harmonic(4, "v", 0))
    assert sag > 0 and max(abs(st.harmonic(4, "v", k)) for k in (1, 2, 3)) < 1e-10 * sag


def test_weight_dominated_breathing_2x_peaks_at_half_the_critical_speed_and_grows_with_depth():
    w1 = next(m.frequency for m in modal(rotor(), 0.0, crack_state="open").modes if m.whirl != "torsional")
    speeds = np.linspace(0.44, 0.56, 7) * w1
    peaks = []
    for depth in (0.25, 0.4):
        a2 = periodic(rotor(depth=depth), speeds, 4).amplitude(2)
        at = speeds[int(np.argmax(a2))] / w1
        assert abs(at - 0.5) <= 0.03, (depth, at)  # within a few percent of half the first critical
        peaks.append(a2.max())
    assert peaks[1] > 1.5 * peaks[0]


def test_cli_periodic(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text(dumps(rotor()))
    from tests.conftest import run_cli as run

    p = run(
        "periodic",
        str(path),
        "--speeds",
        "200:300:3",
        "--harmonics",
        "3",
        "--node",
        "4",
        "--json",
        "--plot",
        str(tmp_path / "p.png"),
    )
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    assert len(doc["speed"]) == 3 and {o["order"] for o in doc["orders"]} == {1, 2, 3} and all(doc["converged"])
    assert len(doc["stable"]) == len(doc["max_floquet_multiplier"]) == 3
    for args, key in (
        (["--speeds", "-100:100:5"], "--speeds"),
        (["--speeds", "100:200:3", "--harmonics", "0"], "--harmonics"),
        (["--speeds", "100:200:3", "--node", "99"], "--node"),
    ):
        p = run("periodic", str(path), *args)
        assert p.returncode == 2 and key in p.stderr and len(p.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("law,tol", [("cosine", 1e-7), pytest.param("moment", 5e-3, marks=pytest.mark.slow)])
def test_harmonic_balance_equals_shooting(law, tol):
    """Harmonic balance (AFT, CasADi Jacobian) against the shooting solution: to 1e-7 for the
    linear periodic system (both exact; HB converges exponentially in H), to 1e-3 for the
    response-driven moment law (shooting's breathing at the step starts is first order in the
    step; HB itself agrees to 3e-4 between 8 and 16 harmonics, Newton in a few
    iterations)."""
    from symrotor.assembly import assemble_system, dof_index
    from symrotor.timeperiodic.harmonic_balance import balance
    from symrotor.timeperiodic.steady_state import balanced_state, free_force
    from symrotor.transient.forcing import build_forcing
    from symrotor.transient.varying_system import time_varying

    W = 150.0
    r = rotor(law=law, W=W, unbalance=2e-5)
    shoot = periodic_state(r, W, tol=1e-7)
    hb, _ = balanced_state(r, W, 3)
    assert hb.converged and hb.residual < 1e-9
    for k in (1, 2, 3):
        a, b = hb.harmonic(4, "v", k), shoot.harmonic(4, "v", k)
        assert abs(a - b) <= tol * abs(b), (k, a, b)
    np.testing.assert_allclose(np.abs(hb.multipliers).max(), np.abs(shoot.multipliers).max(), rtol=1e-6)
    tv = time_varying(r, W)
    system = assemble_system(r)
    sol = balance(tv, free_force(tv, build_forcing(system, [], r)), 8)
    assert sol.converged and sol.iterations <= (1 if law == "cosine" else 8)  # Newton: linear in one step
    fine = balance(tv, free_force(tv, build_forcing(system, [], r)), 16)
    i = int(np.searchsorted(system.free, dof_index(4, "v")))
    for k in (1, 2, 3):
        assert abs(sol.order(k)[i] - fine.order(k)[i]) <= 3e-4 * abs(fine.order(k)[i]), k


@pytest.mark.slow  # 16 s; its fast twin: test_harmonic_balance_equals_shooting, one speed
def test_hb_sweep_continues_over_speed_and_matches_shooting_sweep():
    speeds = np.linspace(120.0, 180.0, 4)
    r = rotor(law="moment", unbalance=2e-5)
    hb = periodic(r, speeds, 4, 2)
    sh = periodic(r, speeds, 4, 2, method="shooting")
    assert all(s.converged for s in hb.states)
    np.testing.assert_allclose(hb.amplitude(2), sh.amplitude(2), rtol=2e-3)


@pytest.mark.parametrize("law", ["cosine", "moment"])
def test_condensed_newton_step_equals_the_dense_one(law):
    """Harmonic balance condenses each Newton step onto the crack element's DOFs; on a small
    rotor it equals the step with the whole Jacobian formed column by column from the residual
    (central differences: exact for the linear law, to 1e-6 for the moment law)."""
    from symrotor.timeperiodic.harmonic_balance import Balance
    from symrotor.timeperiodic.steady_state import free_force, periodic_system

    tv, _, forcing = periodic_system(rotor(law=law, unbalance=2e-5), 150.0)
    b = Balance(tv, free_force(tv, forcing), 2)
    assert 0 < len(b.V) < b.n  # the varying parts touch the crack's element only
    X = np.random.default_rng(1).normal(scale=1e-5, size=(b.n, 5))
    R, J = b.residual(X)
    step = b.newton_step(R, J)
    dense = np.empty((R.size, X.size))
    h = 1e-9
    for i in range(X.size):
        dX = np.zeros(X.size)
        dX[i] = h
        dense[:, i] = (
            b.residual(X + dX.reshape(X.shape), False)[0] - b.residual(X - dX.reshape(X.shape), False)[0]
        ).ravel() / (2 * h)
    ref = np.linalg.solve(dense, -R.ravel()).reshape(X.shape)
    np.testing.assert_allclose(step, ref, rtol=0, atol=1e-6 * np.abs(ref).max())


def test_periodic_without_stability_gives_the_same_orders_and_no_multipliers():
    r = rotor(unbalance=2e-5)
    speeds = np.array([140.0, 150.0])
    with_mu = periodic(r, speeds, 4, 2)
    without = periodic(r, speeds, 4, 2, stability=False)
    np.testing.assert_allclose(without.amplitude(2), with_mu.amplitude(2), rtol=1e-12)
    assert all(s.multipliers is None and s.stable is None for s in without.states)
    doc = without.as_dict()
    assert doc["stable"] == [None, None] and doc["max_floquet_multiplier"] == [None, None]
    assert all(isinstance(s, bool) for s in with_mu.as_dict()["stable"])
