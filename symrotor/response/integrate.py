"""Time-varying systems: an unconditionally stable implicit integrator, full order or
projected onto kept complex modes.

Full order: Newmark's average-acceleration rule (trapezoidal; A-stable, no numerical
damping, second order) on M(t) e'' + Cs(t) e' + K(t) e = Q(t), with the step h = dt / m and
m chosen so that h * w_ref <= H_OMEGA (w_ref: the highest natural frequency of the modes the
load excites, at most 3x the lowest); one n x n solve per step. Reduced: the trapezoidal rule
on E(t) u' = J(t) u + b(t), E = I + L^T dA(t) R, J = Lambda - L^T dB(t) R, b = L^T f(t).
Breathing by switching is evaluated at the start of each step.
"""

from __future__ import annotations

import numpy as np

from symrotor.response.crack_models import TimeVarying
from symrotor.response.forcing import Forcing
from symrotor.response.reduce import ModalBasis

H_OMEGA = 0.02  # max (step x reference frequency): phase error ~ (w h)^2 / 12 per radian


def substeps(dt: float, w_ref: float) -> int:
    return max(1, int(np.ceil(dt * w_ref / H_OMEGA)))


def full_time_varying(tv: TimeVarying, forcing: Forcing, t: np.ndarray, x0: np.ndarray, w_ref: float) -> np.ndarray:
    """Displacements (len(t), n_free), x0 = [e0; v0], by Newmark average acceleration."""
    free = tv.system.free
    n = len(free)
    dt = float(t[1] - t[0])
    m = substeps(dt, w_ref)
    h = dt / m
    e, v = x0[:n].copy(), x0[n:].copy()
    M, Cs, K = tv.matrices(0.0, e)
    a = np.linalg.solve(M, forcing.at(np.array([0.0]))[0][free] - Cs @ v - K @ e)
    out = np.empty((len(t), n))
    out[0] = e
    for k in range(1, len(t)):
        for j in range(m):
            t1 = t[k - 1] + (j + 1) * h
            M, Cs, K = tv.matrices(t1, e)
            ep = e + h * v + h * h / 4 * a
            vp = v + h / 2 * a
            a = np.linalg.solve(M + h / 2 * Cs + h * h / 4 * K, forcing.at(np.array([t1]))[0][free] - Cs @ vp - K @ ep)
            e = ep + h * h / 4 * a
            v = vp + h / 2 * a
        out[k] = e
    return out


def reduced_time_varying(tv: TimeVarying, basis: ModalBasis, forcing: Forcing, t: np.ndarray,
                         u0: np.ndarray, w_ref: float) -> np.ndarray:  # fmt: skip
    """Real states (len(t), 2 n_free) of the kept modes with the time-varying parts projected.

    Every time-varying matrix is a weighted sum of fixed parts X_i (`TimeVarying.weights`),
    so each part is projected once: with dM = sum dw_M,i X_i (dw: weights minus the mean's),
        E = I + sum (dw_M,i Pa_i + dw_C,i Pb_i),   J = Lambda + sum (dw_M,i Pc_i - dw_K,i Pb_i),
    Pa = Lv^T X Re + Le^T X Rv, Pb = Le^T X Re, Pc = Lv^T X Rv (v: velocity rows, e:
    displacement rows); a substep then costs N x N work, not n x n."""
    free = tv.system.free
    n = len(free)
    R, L, lam = basis.R, basis.L, basis.lam
    Rv, Re, Lv, Le = R[:n], R[n:], L[:n], L[n:]
    N = basis.size
    parts = tv.parts
    Pa = np.einsum("ap,iab,bq->ipq", Lv, parts, Re) + np.einsum("ap,iab,bq->ipq", Le, parts, Rv)
    Pb = np.einsum("ap,iab,bq->ipq", Le, parts, Re)
    Pc = np.einsum("ap,iab,bq->ipq", Lv, parts, Rv)
    w0 = tv.mean_weights()
    eye, Lam = np.eye(N), np.diag(lam)

    def system_at(time: float, u: np.ndarray):
        dw = tv.weights(time, np.real(Re @ u)) - w0
        E = eye + np.tensordot(dw[0], Pa, axes=1) + np.tensordot(dw[1], Pb, axes=1)
        J = Lam + np.tensordot(dw[0], Pc, axes=1) - np.tensordot(dw[2], Pb, axes=1)
        b = Le.T @ forcing.at(np.array([time]))[0][free]
        return E, J, b

    dt = float(t[1] - t[0])
    m = substeps(dt, w_ref)
    h = dt / m
    u = u0.astype(complex).copy()
    E0, J0, b0 = system_at(0.0, u)
    out = np.empty((len(t), 2 * n))
    out[0] = np.real(R @ u)
    for k in range(1, len(t)):
        for j in range(m):
            t1 = t[k - 1] + (j + 1) * h
            E1, J1, b1 = system_at(t1, u)
            du0 = np.linalg.solve(E0, J0 @ u + b0)
            # u1 = u + h/2 (du0 + E1^-1 (J1 u1 + b1))  ->  (E1 - h/2 J1) u1 = E1 (u + h/2 du0) + h/2 b1
            u = np.linalg.solve(E1 - h / 2 * J1, E1 @ (u + h / 2 * du0) + h / 2 * b1)
            E0, J0, b0 = E1, J1, b1
        out[k] = np.real(R @ u)
    return out
