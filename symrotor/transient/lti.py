"""Full-order response of the time-invariant system, exact at the samples.

q = [e'; e] on the free DOFs, A q' + B q = f. With the particular solution q_p(t) of the
constant and harmonic parts of f (exact), the homogeneous part propagates by the matrix
exponential Phi = expm(S dt), S = -A^-1 B:  q_k = Phi^k (q_0 - q_p(0)) + q_p(t_k).
The result does not depend on dt beyond sampling.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from symrotor.analysis.eigensolve import state_operator
from symrotor.analysis.state import state_matrices
from symrotor.analysis.static import solve_static
from symrotor.assembly import System
from symrotor.transient.forcing import Forcing


def state_force(system: System, q: np.ndarray) -> np.ndarray:
    """All-DOF force vector(s) -> state vector f = [0; Q_free]."""
    nf = len(system.free)
    out = np.zeros((2 * nf,) + q.shape[1:], dtype=q.dtype)
    out[nf:] = q[system.free]
    return out


def particular(system: System, forcing: Forcing, speed: float, A, B):
    """(q_c, [(Qhat_state, w)]): constant and harmonic particular solutions in state form."""
    nf = len(system.free)
    qc = np.zeros(2 * nf)
    if np.any(forcing.constant):
        qc[nf:] = solve_static(system, forcing.constant)[system.free]
    harm = []
    Ad, Bd = A.toarray(), B.toarray()
    for qh, w in forcing.harmonics:
        if w == 0:
            continue
        harm.append((np.linalg.solve(1j * w * Ad + Bd, state_force(system, qh)), w))
    return qc, harm


def initial_state(system: System, forcing: Forcing) -> np.ndarray:
    """q(0) = [M^-1 P; e0]: an impulse P [N s] is an initial velocity; e0 the initial
    displacement (zero from rest)."""
    nf = len(system.free)
    q0 = np.zeros(2 * nf)
    if forcing.initial_displacement is not None:
        q0[nf:] = forcing.initial_displacement[system.free]
    if np.any(forcing.impulse):
        Mf = system.reduced("M").toarray()
        q0[:nf] = np.linalg.solve(Mf, forcing.impulse[system.free])
    return q0


def evaluate_particular(qc: np.ndarray, harm: list, t: np.ndarray) -> np.ndarray:
    """q_p at times t: (len(t), n)."""
    out = np.broadcast_to(qc, (len(t), len(qc))).copy()
    for qh, w in harm:
        out += np.real(np.exp(1j * w * t)[:, None] * qh[None, :])
    return out


def expm_balanced(X: np.ndarray) -> np.ndarray:
    """expm(X) after a diagonal similarity balancing, X = D Xb D^-1: the state matrices mix
    velocities and displacements (|S dt| ~ 1e6..1e9), balanced |Xb| ~ 10..100, so scaling and
    squaring needs far fewer squarings and loses less accuracy."""
    Xb, (d, _) = sla.matrix_balance(X, permute=False, separate=True)
    return d[:, None] * sla.expm(Xb) / d[None, :]


def full_response(system: System, forcing: Forcing, t: np.ndarray, speed: float) -> np.ndarray:
    """States [e'; e](t_k) on the free DOFs, (len(t), 2 n_free); t uniformly spaced from 0."""
    A, B = state_matrices(system, speed)
    nf = len(system.free)
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    S = state_operator(A, B)
    Phi = expm_balanced(S * dt)
    qc, harm = particular(system, forcing, speed, A, B)
    qp = evaluate_particular(qc, harm, t)
    h = initial_state(system, forcing) - qp[0]
    out = np.empty((len(t), 2 * nf))
    for k in range(len(t)):
        out[k] = (h + qp[k]).real
        h = Phi @ h
    return out
