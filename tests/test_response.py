"""Time response: full vs reduced, closed forms, energy, frequency domain, time-varying path."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.analysis.static import static
from symrotor.assembly import assemble_system, dof_index
from symrotor.model import Rotor
from symrotor.transient import Load, response
from symrotor.verify import ss_shaft


def rel(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


def test_reduced_with_all_modes_equals_full():
    r = ss_shaft(6, speed=400.0)
    loads = [Load("step", 4, "v", 1.0), Load("harmonic", 3, "w", 0.5, 900.0), Load("impulse", 2, "v", 1e-3)]
    full = response(r, loads, 0.02, 1e-5, "full")
    red = response(r, loads, 0.02, 1e-5, "reduced", n_coordinates=10_000)
    for node, dof in ((4, "v"), (4, "w"), (3, "w"), (2, "gamma")):
        assert rel(red.series(node, dof), full.series(node, dof)) < 1e-8


def test_undamped_step_oscillates_about_static():
    r = ss_shaft(6)
    res = response(r, [Load("step", 4, "v", 1.0)], 0.5, 2e-5, "full")
    lam = static(r, [(4, "v", 1.0)]).displacement[3, 0]
    z = res.series(4, "v") / lam
    assert z.max() == pytest.approx(2.0, abs=0.02)
    assert z.mean() == pytest.approx(1.0, abs=0.02)


def test_result_does_not_depend_on_dt_beyond_sampling():
    r = ss_shaft(6, speed=400.0)
    loads = [Load("step", 4, "v", 1.0), Load("harmonic", 4, "w", 1.0, 3000.0)]
    a = response(r, loads, 0.01, 1e-5, "full")
    b = response(r, loads, 0.01, 5e-5, "full")
    np.testing.assert_allclose(a.displacement[::5], b.displacement, rtol=0, atol=1e-9 * np.abs(a.displacement).max())


def test_energy_conserved_undamped_nonrotating_impulse():
    r = ss_shaft(6)
    sysm = assemble_system(r)
    res = response(r, [Load("impulse", 3, "v", 2.0)], 0.05, 1e-5, "full")
    e = res.displacement.reshape(len(res.t), -1)[:, sysm.free]
    v = res.velocity.reshape(len(res.t), -1)[:, sysm.free]
    M, K = sysm.reduced("M").toarray(), sysm.reduced("K").toarray()
    energy = 0.5 * np.einsum("ti,ij,tj->t", v, M, v) + 0.5 * np.einsum("ti,ij,tj->t", e, K, e)
    i = int(np.flatnonzero(sysm.free == dof_index(3, "v"))[0])
    kinetic0 = 0.5 * 2.0**2 * np.linalg.inv(M)[i, i]  # an impulse P gives P^T M^-1 P / 2
    assert energy[0] == pytest.approx(kinetic0, rel=1e-12)
    assert np.ptp(energy) / kinetic0 < 1e-9


def test_harmonic_steady_state_equals_frequency_domain():
    d = ss_shaft(6, speed=400.0).to_dict()
    d["bearing"] = [{"node": 2, "cyy": 5e3, "czz": 5e3}, {"node": 4, "cyy": 5e3, "czz": 5e3}]
    r = Rotor.from_dict(d)
    w = 700.0
    res = response(r, [Load("harmonic", 4, "v", 1.0, w)], 2.0, 1e-4, "full")
    s = assemble_system(r)
    K, M, C, G = (s.reduced(k).toarray() for k in ("K", "M", "C", "G"))
    F = np.zeros(len(s.free), complex)
    F[np.flatnonzero(s.free == dof_index(4, "v"))[0]] = -1j  # sin(w t) = Re(-i e^{i w t})
    X = np.linalg.solve(K - w * w * M + 1j * w * (C + 400.0 * G), F)
    tail = res.t > 1.9
    expect = np.real(np.outer(np.exp(1j * w * res.t[tail]), X))
    got = res.displacement.reshape(len(res.t), -1)[tail][:, s.free]
    assert np.abs(got - expect).max() < 1e-3 * np.abs(expect).max()


def test_paper_4x4_reduced_model_of_example_51():
    r = ss_shaft(6, speed=400.0)
    full = response(r, [Load("step", 4, "v", 1.0)], 0.04, 2e-5, "full")
    red = response(r, [Load("step", 4, "v", 1.0)], 0.04, 2e-5, "reduced", n_coordinates=4)
    assert red.coordinates_kept == 4
    assert rel(red.series(4, "v"), full.series(4, "v")) < 0.03


def test_time_varying_path_agrees_with_time_invariant_when_eps_zero():
    d = ss_shaft(6, speed=400.0).to_dict()
    d["crack"] = [{"x": 0.5, "depth": 0.3}]
    lti = response(Rotor.from_dict(d), [Load("step", 4, "v", 1.0)], 0.006, 2e-5, "full")
    d["crack"][0]["model"] = "cosine"
    d["crack"][0]["frame"] = "rotating"
    d["speed"] = 0.0  # a 'rotating' crack at rest with cos(0) = fully open: the same system
    tv = response(Rotor.from_dict(d), [Load("step", 4, "v", 1.0)], 0.006, 2e-5, "full", tol=1e-4)
    assert tv.time_varying and not lti.time_varying
    assert rel(tv.series(4, "v"), lti.series(4, "v")) < 2e-4  # Gauss-Legendre: 1.3e-5 (Newmark had 9e-4)
    # reduced: the basis is the turn-averaged system, the rest is projected; with every mode
    # the projection is exact, with 8 coordinates it is close
    tv_all = response(Rotor.from_dict(d), [Load("step", 4, "v", 1.0)], 0.006, 2e-5, "reduced", n_coordinates=10_000)
    assert rel(tv_all.series(4, "v"), lti.series(4, "v")) < 2e-3
    tv8 = response(Rotor.from_dict(d), [Load("step", 4, "v", 1.0)], 0.006, 2e-5, "reduced", n_coordinates=8)
    assert rel(tv8.series(4, "v"), lti.series(4, "v")) < 3e-2


def test_eccentricity_couples_torsion():
    d = ss_shaft(6, speed=400.0).to_dict()
    zero = response(Rotor.from_dict(d), [Load("step", 4, "v", 1.0)], 0.01, 2e-5, "full")
    assert np.abs(zero.series(4, "phi")).max() == 0.0
    d["shaft"][0]["eccentricity"] = 1e-3
    res = response(Rotor.from_dict(d), [Load("step", 4, "v", 1.0)], 0.01, 2e-5, "full")
    assert np.abs(res.series(4, "phi")).max() > 0.0


def test_time_varying_integrator_is_fourth_order():
    """Full-order Gauss-Legendre against the exact solution of the same (time-invariant)
    system with 1, 2 and 4 substeps per sample, the sample step resolving the highest mode
    (62 000 rad/s; w h = 0.8 at one substep): halving the step divides the error by ~16."""
    from symrotor.assembly import assemble_system
    from symrotor.transient import integrate
    from symrotor.transient.forcing import build_forcing
    from symrotor.transient.lti import full_response, initial_state
    from symrotor.transient.varying_system import time_varying

    d = ss_shaft(4, speed=0.0).to_dict()
    d["crack"] = [{"x": 0.5, "depth": 0.3, "model": "cosine", "frame": "rotating"}]  # at rest: fully open
    rotor = Rotor.from_dict(d)
    system = assemble_system(rotor)
    forcing = build_forcing(system, [Load("step", 3, "v", 1.0)], rotor)
    dt = 0.8 / 62216.9
    t = np.arange(101) * dt
    nf = len(system.free)
    exact = full_response(system, forcing, t, 0.0)[:, nf:]
    q0 = initial_state(system, forcing)
    x0 = np.concatenate([q0[nf:], q0[:nf]])
    tv = time_varying(rotor, 0.0)
    err = [rel(integrate.full_time_varying(tv, forcing, t, x0, m), exact) for m in (1, 2, 4)]
    assert err[0] / err[1] > 12 and err[1] / err[2] > 12 and err[2] > 1e-10, err


def test_step_doubling_meets_its_tolerance():
    """The error-controlled full-order steps of a time-varying system (eccentricity: M(t)),
    against a converged run of the same integrator (64 substeps, 8x finer than needed)."""
    rotor = Rotor.from_dict({**ss_shaft(6, speed=300.0).to_dict(), "crack": [{"x": 0.5, "depth": 0.4}]})
    d = rotor.to_dict()
    d["shaft"][0]["eccentricity"] = 1e-3
    rotor = Rotor.from_dict(d)
    loads = [Load("step", 4, "v", 1.0)]
    res = response(rotor, loads, 0.01, 5e-5, "full", tol=0.01)
    from symrotor.transient.stepping import stepped

    ref, _ = stepped(rotor, loads, res.t, 64)
    m = res.notes["integrator"]["substeps_per_sample"]
    assert 1 < m < 64
    for node, dof in ((4, "v"), (4, "phi")):
        assert rel(res.series(node, dof), ref[:, node - 1, "v w beta gamma phi".split().index(dof)]) < 0.01


def test_rotating_crack_modulates_the_response():
    d = ss_shaft(6, speed=300.0).to_dict()
    d["crack"] = [{"x": 0.5, "depth": 0.5, "frame": "rotating"}]
    rot = response(Rotor.from_dict(d), [Load("step", 4, "v", 1.0)], 0.03, 2e-5, "full")
    d["crack"][0]["frame"] = "inertial"
    fix = response(Rotor.from_dict(d), [Load("step", 4, "v", 1.0)], 0.03, 2e-5, "full")
    assert rel(rot.series(4, "v"), fix.series(4, "v")) > 1e-2
    assert np.abs(rot.series(4, "w")).max() > np.abs(fix.series(4, "w")).max()


def test_unbalance_steady_state_is_a_forward_circle():
    d = ss_shaft(6, speed=500.0).to_dict()
    d["disk"] = [{"node": 4, "mass": 5.0, "Ip": 0.02, "Id": 0.01, "unbalance": 1e-4}]
    d["bearing"] = [{"node": 2, "cyy": 5e3, "czz": 5e3}, {"node": 4, "cyy": 5e3, "czz": 5e3}]
    res = response(Rotor.from_dict(d), [Load("step", 4, "v", 0.0)], 1.5, 1e-4, "full")
    tail = res.t > 1.4
    v, w = res.series(4, "v")[tail], res.series(4, "w")[tail]
    radius = np.hypot(v, w)
    assert np.ptp(radius) < 1e-3 * radius.mean()  # isotropic rotor: circular orbit
    # forward: the orbit turns from +Y to +Z
    assert np.mean(v[:-1] * np.diff(w) - w[:-1] * np.diff(v)) > 0


def test_static_correction_recovers_truncated_static_part():
    r = ss_shaft(6, speed=400.0)
    loads = [Load("step", 3, "v", 1.0), Load("harmonic", 3, "w", 0.5, 900.0)]
    full = response(r, loads, 0.02, 1e-5, "full")
    plain = response(r, loads, 0.02, 1e-5, "reduced", n_coordinates=4, correction=False)
    corr = response(r, loads, 0.02, 1e-5, "reduced", n_coordinates=4)  # the correction is on by default
    for dof in ("v", "w"):
        e_plain = rel(plain.series(3, dof), full.series(3, dof))
        e_corr = rel(corr.series(3, dof), full.series(3, dof))
        assert e_corr < 0.6 * e_plain  # measured: 0.53 (v), 0.28 (w)
    # with every mode kept there is nothing left to correct
    every = response(r, loads, 0.02, 1e-5, "reduced", n_coordinates=10_000, correction=True)
    assert rel(every.series(3, "v"), full.series(3, "v")) < 1e-8


def test_sparse_full_order_stepping_equals_the_dense_steps():
    """The sparse factorized Gauss-Legendre steps (models above DENSE_STEPPING free DOFs) take the
    same steps as the dense ones."""
    from symrotor.transient import integrate
    from symrotor.transient.forcing import build_forcing

    system = assemble_system(ss_shaft(12, speed=500.0))
    forcing = build_forcing(system, [Load("step", 7, "v", 1.0)], ss_shaft(12, speed=500.0))
    free = system.free
    M, K = system.reduced("M"), system.reduced("K")
    Cs = (500.0 * system.reduced("G") + system.reduced("C")).tocsr()
    force = lambda times: forcing.at(times)[:, free]  # noqa: E731
    t = np.linspace(0.0, 0.004, 201)
    x0 = np.zeros(2 * len(free))
    dense = (M.toarray(), Cs.toarray(), K.toarray())
    for m in (1, 3):
        ref = integrate.gauss_legendre_full(lambda _t, _e: dense, force, t, x0, m, constant=True)
        got = integrate.gauss_legendre_full(lambda _t, _e: (M, Cs, K), force, t, x0, m, constant=True)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-10 * np.abs(ref).max())


def test_large_full_order_model_is_stepped_within_tol_of_its_exponential(monkeypatch):
    """Above EXPM_STATES states the full model is stepped (sparse, factorized once, the step
    halved to tol): within tol of the matrix exponential of the same model, which it replaces
    because the exponential's cost grows as the cube (333 s at 4000 states, 12 GB at 20 000)."""
    import symrotor.transient.solve as solve

    rotor = ss_shaft(125)  # 625 free DOFs: 1250 states, just above the bound
    load = [Load("step", 40, "v", 1.0)]
    stepped = response(rotor, load, 0.004, 1e-5, "full", tol=1e-3)
    assert "integrator" in stepped.notes and stepped.notes["integrator"]["step_error_estimate"] <= 1e-3
    monkeypatch.setattr(solve, "EXPM_STATES", 10**6)
    exact = response(rotor, load, 0.004, 1e-5, "full")
    assert "integrator" not in exact.notes
    assert rel(stepped.series(40, "v"), exact.series(40, "v")) <= 1e-3
