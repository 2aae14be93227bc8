"""A crack that turns with the shaft: its equations of motion are Lagrange's equations of the
rotor's kinetic and strain energies, the moving interpolation included."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from symrotor.assembly import assemble_system
from symrotor.model import Rotor
from symrotor.transient.speed import SpeedProfile
from symrotor.transient.varying_system import time_varying
from symrotor.verify import ss_shaft


def _rotor(frame: str) -> Rotor:
    d = ss_shaft(6).to_dict()
    d["crack"] = [{"x": 0.45, "depth": 0.4, "angle": 20.0, "frame": frame, "model": "open"}]
    d["disk"] = [{"node": 3, "mass": 3.0, "Ip": 0.02, "Id": 0.01}]
    return Rotor.from_dict(d)


def _energies(rotor: Rotor, theta: float):
    """Free-DOF M, Gst, Wv, Wq, K of the rotor with its crack at angle theta [rad], assembled
    directly (not through the angle series)."""
    c = rotor.crack[0]
    s = assemble_system(rotor.with_cracks((replace(c, angle=float(np.rad2deg(theta))),)))
    f = s.free
    return [x[f][:, f].toarray() for x in (s.M, s.Gst, s.Wv, s.Wq, s.K)]


def test_turning_crack_equations_are_lagranges_equations():
    """T = 1/2 e'^T M(th) e' + W e'^T (Gst(th) + Wv(th)) e + W^2/2 e^T Wq(th) e and
    U = 1/2 e^T K(th) e with th = th0 + angle(t) during a run-up (W' != 0): along a trajectory
    e(t), d/dt dT/de' - dT/de + dU/de (the time derivative by central differences of matrices
    assembled at each angle) equals M(t) e'' + Cs(t) e' + K(t) e of the time-varying model."""
    rotor = _rotor("rotating")
    profile = SpeedProfile(200.0, 900.0, 0.05)
    tv = time_varying(rotor, profile)
    th0 = np.deg2rad(rotor.crack[0].angle)
    n = len(tv.system.free)
    rng = np.random.default_rng(3)
    a, b, c = rng.standard_normal((3, n)) * np.array([1.0, 300.0, 1e5])[:, None]
    e = lambda t: a + b * t + c * t * t  # noqa: E731
    de = lambda t: b + 2 * c * t  # noqa: E731
    C = tv.system.C[tv.system.free][:, tv.system.free].toarray()

    def momentum(t: float) -> np.ndarray:  # dT/de'
        M, Gst, Wv, _, _ = _energies(rotor, th0 + float(profile.angle(t)))
        W = float(profile.speed(t))
        return M @ de(t) + W * (Gst + Wv) @ e(t)

    for t in (0.004, 0.021, 0.037):
        h = 2e-6
        dp = (momentum(t + h) - momentum(t - h)) / (2 * h)
        M, Gst, Wv, Wq, K = _energies(rotor, th0 + float(profile.angle(t)))
        W = float(profile.speed(t))
        dT_de = W * (Gst + Wv).T @ de(t) + W * W * Wq @ e(t)
        lagrange = dp - dT_de + K @ e(t) + C @ de(t)
        Mt, Cs, Kt = tv.matrices(t, None)
        model = Mt @ (2 * c) + Cs @ de(t) + Kt @ e(t)
        assert np.linalg.norm(model - lagrange) < 1e-8 * np.linalg.norm(lagrange)
        # the check sees the moving interpolation: its terms (6e-6 of the whole here, a small
        # physical effect) are 600 times the tolerance
        moving = W * (Wv - Wv.T) @ de(t) - W * W * Wq @ e(t)
        assert np.linalg.norm(moving) > 1e-6 * np.linalg.norm(lagrange)


def test_moving_interpolation_vanishes_without_a_crack_or_a_turn():
    """Wv and Wq are the cracked and uncracked planes' inertia differences: zero for an
    uncracked rotor, and a crack fixed in space gets no such terms in its equations."""
    un = assemble_system(Rotor.from_dict(ss_shaft(6).to_dict()))
    assert un.Wv.nnz == 0 and un.Wq.nnz == 0
    cracked = assemble_system(_rotor("rotating"))
    assert abs(cracked.Wv).max() > 1e-6 * abs(cracked.M).max()
    fixed = time_varying(_rotor("inertial"), SpeedProfile(200.0, 900.0, 0.05))
    assert fixed.cracks[0].n_parts == 4 * 5  # no Wv, Wskew, Wq series
