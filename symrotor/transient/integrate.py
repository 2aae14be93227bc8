"""Time-varying systems: an A-stable implicit integrator of order 4, full order or projected
onto kept complex modes.

Both paths write the system as P(t) x' = Q(t) x + r(t) and take 2-stage Gauss-Legendre steps
(the implicit Runge-Kutta method of order 4; A-stable, no numerical damping, and for
x' = i w x its amplification is the (2,2) Pade approximant of e^{i w h}: phase error
(w h)^4 / 4320 per radian). The step h = dt / m is chosen so that h * w_ref <= H_OMEGA = 0.1
(w_ref: the highest natural frequency of the modes the load excites, at most 3x the lowest):
the phase error per radian is 2e-8 at w_ref and 2e-4 at 10 w_ref, where the trapezoidal rule
at the former w h = 0.02 had 3.3e-5 and 3.3e-3. Measured on Figs 5-6 against a converged
reference: full-order errors 0.13 % (v), 0.2 % (w), 5.7 % (phi), were 0.19 %, 1.0 %, 19 %.
  Full order: x = [e; v], P = diag(I, M(t)), Q = [[0, I], [-K(t), -Cs(t)]], r = [0; F(t)]
  (solved for the stage accelerations only, see `full_time_varying`).
  Reduced: E(t) u' = J(t) u + b(t), E = I + L^T dA(t) R, J = Lambda - L^T dB(t) R, b = L^T f(t).
Breathing by switching is evaluated at the start of each step.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from symrotor.transient.crack_models import TimeVarying
from symrotor.transient.forcing import Forcing
from symrotor.transient.reduce import ModalBasis

H_OMEGA = 0.1  # max (step x reference frequency): Gauss-Legendre phase error 2e-8 per radian there

_R3 = np.sqrt(3.0)
GAUSS_C = (0.5 - _R3 / 6, 0.5 + _R3 / 6)
GAUSS_A = ((0.25, 0.25 - _R3 / 6), (0.25 + _R3 / 6, 0.25))


def substeps(dt: float, w_ref: float) -> int:
    return max(1, int(np.ceil(dt * w_ref / H_OMEGA)))


def gauss_step(system: Callable[[float], tuple], t: float, x: np.ndarray, h: float) -> np.ndarray:
    """One 2-stage Gauss-Legendre step of P(t) x' = Q(t) x + r(t); `system(t) -> (P, Q, r)`."""
    (P1, Q1, r1), (P2, Q2, r2) = system(t + GAUSS_C[0] * h), system(t + GAUSS_C[1] * h)
    (a11, a12), (a21, a22) = GAUSS_A
    big = np.block([[P1 - h * a11 * Q1, -h * a12 * Q1], [-h * a21 * Q2, P2 - h * a22 * Q2]])
    k = np.linalg.solve(big, np.concatenate([Q1 @ x + r1, Q2 @ x + r2]))
    n = len(x)
    return x + 0.5 * h * (k[:n] + k[n:])


def full_time_varying(tv: TimeVarying, forcing: Forcing, t: np.ndarray, x0: np.ndarray, w_ref: float) -> np.ndarray:
    """Displacements (len(t), n_free), x0 = [e0; v0], by Gauss-Legendre steps.

    The stage slopes of e are eliminated (k_e,i = v + h sum_j a_ij k_v,j), leaving one 2n
    system for the stage accelerations k_v,i:
        sum_j [delta_ij M_i + h a_ij Cs_i + h^2 (a^2)_ij K_i] k_v,j = F_i - Cs_i v - K_i (e + c_i h v),
    with M_i, Cs_i, K_i, F_i at t + c_i h."""
    free = tv.system.free
    n = len(free)
    dt = float(t[1] - t[0])
    m = substeps(dt, w_ref)
    h = dt / m
    A = np.array(GAUSS_A)
    A2 = A @ A
    e, v = x0[:n].astype(float).copy(), x0[n:].astype(float).copy()
    out = np.empty((len(t), n))
    out[0] = e
    big = np.empty((2 * n, 2 * n))
    rhs = np.empty(2 * n)
    for k in range(1, len(t)):
        for j in range(m):
            t0 = t[k - 1] + j * h
            for i, ci in enumerate(GAUSS_C):
                M, Cs, K = tv.matrices(t0 + ci * h, e)  # breathing by switching: e at the step's start
                rows = slice(i * n, (i + 1) * n)
                for jj in range(2):
                    big[rows, jj * n : (jj + 1) * n] = (M if i == jj else 0.0) + h * A[i, jj] * Cs + h * h * A2[i, jj] * K
                rhs[rows] = forcing.at(np.array([t0 + ci * h]))[0][free] - Cs @ v - K @ (e + ci * h * v)
            kv = np.linalg.solve(big, rhs).reshape(2, n)
            ke = v[None, :] + h * (A @ kv)
            e = e + 0.5 * h * (ke[0] + ke[1])
            v = v + 0.5 * h * (kv[0] + kv[1])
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

    state = {"e": np.real(Re @ u0)}  # displacements at the step's start (breathing by switching)

    def system_at(time: float):
        dw = tv.weights(time, state["e"]) - w0
        E = eye + np.tensordot(dw[0], Pa, axes=1) + np.tensordot(dw[1], Pb, axes=1)
        J = Lam + np.tensordot(dw[0], Pc, axes=1) - np.tensordot(dw[2], Pb, axes=1)
        return E, J, Le.T @ forcing.at(np.array([time]))[0][free]

    dt = float(t[1] - t[0])
    m = substeps(dt, w_ref)
    h = dt / m
    u = u0.astype(complex).copy()
    out = np.empty((len(t), 2 * n))
    out[0] = np.real(R @ u)
    for k in range(1, len(t)):
        for j in range(m):
            state["e"] = np.real(Re @ u)
            u = gauss_step(system_at, t[k - 1] + j * h, u, h)
        out[k] = np.real(R @ u)
    return out
