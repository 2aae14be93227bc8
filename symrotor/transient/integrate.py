"""Time-varying systems: an A-stable implicit integrator of order 4, full order or projected
onto kept complex modes.

Both paths write the system as P(t) x' = Q(t) x + r(t) and take 2-stage Gauss-Legendre steps
(the implicit Runge-Kutta method of order 4; A-stable, no numerical damping, and for
x' = i w x its amplification is the (2,2) Pade approximant of e^{i w h}: phase error
(w h)^4 / 4320 per radian). The number of substeps m per sample interval is error-controlled
(`doubled`): m = 1, 2, 4, ... until the change of the displacement histories from m to 2m is
within the tolerance (the finer run's error is then about 1/15 of it, order 4), at most the m
that resolves the highest frequency with h * w <= H_OMEGA = 0.1 (phase error 2e-8 per radian).
Measured on Fig. 6 against a converged reference: with a fixed h * w_ref <= 0.1 on the reduced
basis's frequency the full-order phi was 4.9 % off; error-controlled at 1 % it is 0.3 %.
  Full order: x = [e; v], P = diag(I, M(t)), Q = [[0, I], [-K(t), -Cs(t)]], r = [0; F(t)]
  (solved for the stage accelerations only, see `full_time_varying`).
  Reduced: E(t) u' = J(t) u + b(t), E = I + L^T dA(t) R, J = Lambda - L^T dB(t) R, b = L^T f(t).
Breathing by switching is evaluated at the start of each step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from symrotor.transient.crack_models import TimeVarying
from symrotor.transient.forcing import Forcing
from symrotor.transient.reduce import ModalBasis, real_coordinates

H_OMEGA = 0.1  # max (step x reference frequency): Gauss-Legendre phase error 2e-8 per radian there

_R3 = np.sqrt(3.0)
GAUSS_C = (0.5 - _R3 / 6, 0.5 + _R3 / 6)
GAUSS_A = ((0.25, 0.25 - _R3 / 6), (0.25 + _R3 / 6, 0.25))


def substeps(dt: float, w_ref: float) -> int:
    return max(1, int(np.ceil(dt * w_ref / H_OMEGA)))


def stage_matrix(P1: np.ndarray, Q1: np.ndarray, P2: np.ndarray, Q2: np.ndarray, h: float) -> np.ndarray:
    """The matrix of the stage slopes of a 2-stage Gauss-Legendre step of P x' = Q x + r:
    [[P1 - h a11 Q1, -h a12 Q1], [-h a21 Q2, P2 - h a22 Q2]] (P, Q at the two stage times;
    stacks of matrices give a stack)."""
    N = P1.shape[-1]
    big = np.empty(P1.shape[:-2] + (2 * N, 2 * N), dtype=np.result_type(P1, Q1, P2, Q2))
    for i, (P, Q) in enumerate(((P1, Q1), (P2, Q2))):  # filled in place (np.block copies twice)
        rows = slice(i * N, (i + 1) * N)
        for j in range(2):
            big[..., rows, j * N : (j + 1) * N] = (-h * GAUSS_A[i][j]) * Q
        big[..., rows, i * N : (i + 1) * N] += P
    return big


def acceleration_matrix(stages: list[tuple[np.ndarray, np.ndarray, np.ndarray]], h: float) -> np.ndarray:
    """The 2n x 2n matrix of the stage accelerations of a 2-stage Gauss-Legendre step of
    M e'' + Cs e' + K e = F with the stage slopes of e eliminated:
    B_ij = delta_ij M_i + h a_ij Cs_i + h^2 (a^2)_ij K_i, `stages` = [(M, Cs, K) at t + c_i h]."""
    n = stages[0][0].shape[0]
    A = np.array(GAUSS_A)
    A2 = A @ A
    B = np.empty((2 * n, 2 * n), dtype=np.result_type(*stages[0]))
    for i, (M, Cs, K) in enumerate(stages):
        for j in range(2):
            blk = (h * A[i, j]) * Cs + (h * h * A2[i, j]) * K
            B[i * n : (i + 1) * n, j * n : (j + 1) * n] = blk + M if i == j else blk
    return B


def gauss_step(system: Callable[[float], tuple], t: float, x: np.ndarray, h: float) -> np.ndarray:
    """One 2-stage Gauss-Legendre step of P(t) x' = Q(t) x + r(t); `system(t) -> (P, Q, r)`."""
    (P1, Q1, r1), (P2, Q2, r2) = system(t + GAUSS_C[0] * h), system(t + GAUSS_C[1] * h)
    big = stage_matrix(P1, Q1, P2, Q2, h)
    k = np.linalg.solve(big, np.concatenate([Q1 @ x + r1, Q2 @ x + r2]))
    n = len(x)
    return x + 0.5 * h * (k[:n] + k[n:])


def doubled(
    run: Callable[[int], np.ndarray],
    change: Callable[[np.ndarray, np.ndarray], float],
    tol: float,
    m_max: int,
    coarse: Callable[[], tuple[np.ndarray, slice]] | None = None,
) -> tuple[np.ndarray, int, float]:
    """Step doubling: (histories, substeps m, estimate) with m = 1, 2, 4, ... until
    change(run(m/2), run(m)) <= tol or m >= m_max; the estimate is that change (it bounds the
    coarser run; the finer one returned is about 15x better for an order-4 method).

    `coarse() -> (histories, rows)`: the same run at twice the step (on every other sample,
    half the work), compared first with run(1)'s `rows`; when that is within tol, run(1) is
    returned without a run(2), which would cost twice as much."""
    m, e = 1, run(1)
    est = float("inf")
    if coarse is not None and m < m_max and len(e) > 2:
        ec, rows = coarse()
        est = change(ec, e[rows])
        if est <= tol:
            return e, 1, est
    while m < m_max:
        e2 = run(2 * m)
        est = change(e, e2)
        m, e = 2 * m, e2
        if est <= tol:
            break
    return e, m, est


def full_time_varying(tv: TimeVarying, forcing: Forcing, t: np.ndarray, x0: np.ndarray, m: int) -> np.ndarray:
    """Displacements (len(t), n_free), x0 = [e0; v0], by m Gauss-Legendre steps per sample."""
    return gauss_legendre_full(tv.matrices, forcing, tv.system.free, t, x0, m, constant=not tv.varying.any())


def gauss_legendre_full(
    matrices: Callable[[float, np.ndarray], tuple],
    forcing: Forcing,
    free: np.ndarray,
    t: np.ndarray,
    x0: np.ndarray,
    m: int,
    constant: bool = False,
) -> np.ndarray:
    """Displacements (len(t), n_free) by m Gauss-Legendre steps per sample of M e'' + Cs e' + K e = F,
    `matrices(t, e) -> (M, Cs, K)` dense on the free DOFs (`constant`: factorized once).

    The stage slopes of e are eliminated (k_e,i = v + h sum_j a_ij k_v,j), leaving one 2n
    system for the stage accelerations k_v,i:
        sum_j [delta_ij M_i + h a_ij Cs_i + h^2 (a^2)_ij K_i] k_v,j = F_i - Cs_i v - K_i (e + c_i h v),
    with M_i, Cs_i, K_i, F_i at t + c_i h."""
    n = len(free)
    h = float(t[1] - t[0]) / m
    A = np.array(GAUSS_A)
    e, v = x0[:n].astype(float).copy(), x0[n:].astype(float).copy()
    out = np.empty((len(t), n))
    out[0] = e
    rhs = np.empty(2 * n)
    c = np.array(GAUSS_C)
    factors = None
    for k in range(1, len(t)):
        forces = forcing.at(t[k - 1] + (np.arange(m)[:, None] + c[None, :]).ravel() * h)[:, free].reshape(m, 2, n)
        for j in range(m):
            t0 = t[k - 1] + j * h
            stages = [matrices(t0 + ci * h, e) for ci in GAUSS_C]  # breathing by switching: e at the step's start
            if factors is None:
                big = acceleration_matrix(stages, h)
            for i, (ci, (_, Cs, K)) in enumerate(zip(GAUSS_C, stages, strict=True)):
                rhs[i * n : (i + 1) * n] = forces[j, i] - Cs @ v - K @ (e + ci * h * v)
            if constant:
                factors = factors or sla.lu_factor(big)
                kv = sla.lu_solve(factors, rhs).reshape(2, n)
            else:
                kv = np.linalg.solve(big, rhs).reshape(2, n)
            ke = v[None, :] + h * (A @ kv)
            e = e + 0.5 * h * (ke[0] + ke[1])
            v = v + 0.5 * h * (kv[0] + kv[1])
        out[k] = e
    return out


@dataclass(frozen=True)
class Projected:
    """The time-varying parts projected on a modal basis (R, L): with dw the weights minus the
    mean system's, E = I + sum (dw_M,i Pa_i + dw_C,i Pb_i), J = Lambda + sum (dw_M,i Pc_i -
    dw_K,i Pb_i), Pa = Lv^T X Re + Le^T X Rv, Pb = Le^T X Re, Pc = Lv^T X Rv (v: velocity rows,
    e: displacement rows). Only the parts whose weights differ from the mean's are projected;
    the constant differences are in E0, J0."""

    used: np.ndarray  # indices of the projected parts
    var: np.ndarray  # (3, len(used)) the weights that change with time
    w0: np.ndarray  # (3, len(used)) mean weights
    Pa: np.ndarray
    Pb: np.ndarray
    Pc: np.ndarray
    E0: np.ndarray
    J0: np.ndarray

    @staticmethod
    def of(tv: TimeVarying, lam: np.ndarray, R: np.ndarray, L: np.ndarray) -> Projected:
        n = len(tv.system.free)
        Rv, Re, Lv, Le = R[:n], R[n:], L[:n], L[n:]
        w0 = tv.mean_weights()
        var = tv.varying
        dw_fixed = np.where(var, 0.0, tv.weights(0.0, np.zeros(n)) - w0)  # the constant part of dw
        used = np.flatnonzero(var.any(axis=0) | (dw_fixed != 0).any(axis=0))
        parts = tv.parts[used]
        XRe, XRv = parts @ Re, parts @ Rv  # (parts, n, N): matrix products, not a 4-index einsum
        Pa = Lv.T @ XRe + Le.T @ XRv
        Pb, Pc = Le.T @ XRe, Lv.T @ XRv
        dE, dJ = _terms(dw_fixed[:, used], Pa, Pb, Pc)
        return Projected(used, var[:, used], w0[:, used], Pa, Pb, Pc, np.eye(len(lam)) + dE, np.diag(lam) + dJ)

    def transformed(self, Q: np.ndarray, Qi: np.ndarray) -> Projected:
        """The same in coordinates w with u = Q w (`reduce.real_coordinates`: real matrices)."""

        def sim(X: np.ndarray) -> np.ndarray:
            return np.real(Qi @ X @ Q)

        return Projected(
            self.used, self.var, self.w0, sim(self.Pa), sim(self.Pb), sim(self.Pc), sim(self.E0), sim(self.J0)
        )

    def terms(self, dw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(dE, dJ) for weight differences dw (..., 3, len(used)) at the varying entries."""
        return _terms(dw, self.Pa, self.Pb, self.Pc)

    def varying_dw(self, weights: np.ndarray) -> np.ndarray:
        """Weights (..., 3, N_PARTS) -> their differences from the mean at the varying entries."""
        return np.where(self.var, weights[..., self.used] - self.w0, 0.0)


def _terms(dw: np.ndarray, Pa: np.ndarray, Pb: np.ndarray, Pc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """dE = m Pa + c Pb and dJ = m Pc - k Pb for weights dw (..., 3, P) = (m, c, k): one matrix
    product each."""
    m, c, k = dw[..., 0, :], dw[..., 1, :], dw[..., 2, :]
    dE = np.tensordot(np.concatenate([m, c], axis=-1), np.concatenate([Pa, Pb]), axes=1)
    dJ = np.tensordot(np.concatenate([m, -k], axis=-1), np.concatenate([Pc, Pb]), axes=1)
    return dE, dJ


def coupled_amplitudes(tv: TimeVarying, lam: np.ndarray, R: np.ndarray, L: np.ndarray, amp: np.ndarray) -> np.ndarray:
    """First-order estimate of the amplitudes the time-varying parts pass from modes with
    coordinate amplitudes `amp` to every mode j: u_j' = lam_j u_j + sum_i (dJ_ji - dE_ji lam_i) u_i,
    driven near the frequency of i, so |u_j| ~ sum_i |dJ_ji - dE_ji lam_i| amp_i / |i Im lam_i - lam_j|,
    with the largest weights over a turn (a mode the loads do not reach, such as torsion through
    the eccentricity coupling, still ranks by what the coupling gives it)."""
    proj = Projected.of(tv, lam, R, L)
    if not proj.var.any():
        return np.zeros_like(amp)
    times = np.linspace(0.0, 2 * np.pi / max(abs(tv.speed), 1.0), 33)
    if tv.state_dependent:  # the crack fully open and fully closed at every angle
        times = np.concatenate([times, times])
        turn = tv.weights_many(times, np.repeat([0.0, 1.0], 33)[:, None] * np.ones(len(tv.cracks)))
    else:
        turn = tv.weights_many(times)
    dw = np.abs(proj.varying_dw(turn)).max(axis=0)
    absP = [np.abs(P) for P in (proj.Pa, proj.Pb, proj.Pc)]
    dE, dJ = _terms(dw, *absP)
    dJ = dJ + 2 * np.tensordot(dw[2], absP[1], axes=1)  # |a - b| <= |a| + |b|: the K term with its sign made positive
    drive = (dJ + dE * np.abs(lam)[None, :]) * amp[None, :]
    gap = np.abs(1j * lam.imag[None, :] - lam[:, None])
    return (drive / np.maximum(gap, 1e-9 * np.abs(lam).max())).sum(axis=1)


def reduced_time_varying(
    tv: TimeVarying, basis: ModalBasis, forcing: Forcing, t: np.ndarray, u0: np.ndarray, m: int
) -> np.ndarray:
    """Real states (len(t), 2 n_free) of the kept modes with the time-varying parts projected
    (`Projected`), m Gauss-Legendre steps per sample: a substep costs N x N work, not n x n."""
    free = tv.system.free
    n = len(free)
    R, L, lam = basis.R, basis.L, basis.lam
    Re, Le = R[n:], L[n:]
    proj = Projected.of(tv, lam, R, L)
    moving = proj.var.any()
    state = {"e": np.real(Re @ u0)}  # displacements at the step's start (breathing by switching)

    def system_at(time: float):
        b = Le.T @ forcing.at(np.array([time]))[0][free]
        if not moving:
            return proj.E0, proj.J0, b
        dE, dJ = proj.terms(proj.varying_dw(tv.weights(time, state["e"])))
        return proj.E0 + dE, proj.J0 + dJ, b

    h = float(t[1] - t[0]) / m
    real = None if tv.state_dependent else real_coordinates(lam)
    if not tv.state_dependent and real is None and basis.size < BATCH_BELOW:
        return np.real(_batched_modal_steps(tv, Le, proj, forcing, t, m, h, u0) @ R.T)
    if real is not None:  # batched in real coordinates at any size (the chunks bound the memory)
        Q, Qi = real
        Le_w, u0_w, R_w = np.real(Le @ Qi.T), np.real(Qi @ u0), np.real(R @ Q)  # b = Q^-1 L^T f: real
        W = _batched_modal_steps(tv, Le_w, proj.transformed(Q, Qi), forcing, t, m, h, u0_w)
        return W @ R_w.T
    u = u0.astype(complex).copy()
    out = np.empty((len(t), 2 * n))
    out[0] = np.real(R @ u)
    for k in range(1, len(t)):
        for j in range(m):
            state["e"] = np.real(Re @ u)
            u = gauss_step(system_at, t[k - 1] + j * h, u, h)
        out[k] = np.real(R @ u)
    return out


BATCH_BELOW = 24  # complex coordinates below which batched step matrices are cheaper (measured, Fig. 5 rotor)
CHUNK_BYTES = 32 * 1024**2  # working memory of one batch of Gauss-Legendre step matrices


def _batched_modal_steps(
    tv: TimeVarying, Le: np.ndarray, proj: Projected, forcing: Forcing, t: np.ndarray, m: int, h: float, u0: np.ndarray
) -> np.ndarray:
    """Modal coordinates (len(t), N) when the system does not depend on the state: every step's
    matrices are formed and factorized in batches. A Gauss-Legendre step of E u' = J u + b is
    affine, u+ = Phi u + g, with [k1; k2] = big^-1 ([J1; J2] u + [b1; b2]); the m substeps of
    each sample are composed in batch (Psi = Phi_m ... Phi_1), leaving one N x N product per
    sample for the sequential recurrence."""
    N = len(u0)
    free = tv.system.free
    c = np.array(GAUSS_C)
    per_sample = m * 2 * (2 * N) * (2 * N + N + 1) * 16
    S = max(1, min(len(t) - 1, CHUNK_BYTES // max(per_sample, 1)))
    eye = np.eye(N)
    dtype = np.result_type(u0, Le, proj.E0)
    U = np.empty((len(t), N), dtype=dtype)
    U[0] = u = u0.astype(dtype)
    for k0 in range(1, len(t), S):
        ks = np.arange(k0, min(k0 + S, len(t)))
        tau = (t[ks - 1][:, None, None] + (np.arange(m)[None, :, None] + c[None, None, :]) * h).ravel()  # (S m 2,)
        dE, dJ = proj.terms(proj.varying_dw(tv.weights_many(tau)))
        E = (proj.E0 + dE).reshape(-1, 2, N, N)
        J = (proj.J0 + dJ).reshape(-1, 2, N, N)
        b = (forcing.at(tau)[:, free] @ Le).reshape(-1, 2, N)
        big = stage_matrix(E[:, 0], J[:, 0], E[:, 1], J[:, 1], h)
        rhs = np.empty((len(E), 2 * N, N + 1), dtype=np.result_type(J, b))
        for i in range(2):
            rhs[:, i * N : (i + 1) * N, :N], rhs[:, i * N : (i + 1) * N, N] = J[:, i], b[:, i]
        X = np.linalg.solve(big, rhs)
        half = 0.5 * h * (X[:, :N] + X[:, N:])  # (S m, N, N + 1)
        Phi = (eye + half[:, :, :N]).reshape(len(ks), m, N, N)
        g = half[:, :, N].reshape(len(ks), m, N)
        Psi, G = Phi[:, 0], g[:, 0]
        for j in range(1, m):
            Psi = Phi[:, j] @ Psi
            G = np.einsum("spq,sq->sp", Phi[:, j], G) + g[:, j]
        for i in range(len(ks)):
            u = Psi[i] @ u + G[i]
            U[ks[i]] = u
    return U
