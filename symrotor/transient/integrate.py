"""Time-varying systems: an A-stable implicit integrator of order 4, for the full model or
one projected on a Ritz basis (`varying_basis`).

M(t) e'' + Cs(t) e' + K(t) e = F(t) is stepped by the 2-stage Gauss-Legendre method (the
implicit Runge-Kutta method of order 4; A-stable, no numerical damping, and for x' = i w x
its amplification is the (2,2) Pade approximant of e^{i w h}: phase error (w h)^4 / 4320 per
radian), with the stage slopes of e eliminated so that each step solves one system of 2n for
the stage accelerations (`gauss_legendre`). Every step is an affine map of the state
[e; e'] (`gauss_legendre.affine_steps`); when the system does not depend on its state the maps are formed
and factorized in batches and only their products run in sequence (`batched_steps`).

The step is error-controlled (`halved`): it starts from the largest dt 2^j that resolves the
band the response carries (h w <= H_BAND; a step may span several samples, which are then
interpolated), and is halved until the change of the displacement histories from 2h to h is
within the tolerance (the finer run's error is then about 1/15 of it, order 4), at the
smallest the step that resolves the highest frequency with h * w <= H_OMEGA = 0.1 (phase
error 2e-8 per radian). Measured on Fig. 6
against a converged reference: with a fixed h * w_ref <= 0.1 on the reduced basis's frequency
the full-order phi was 4.9 % off; error-controlled at 1 % it is 0.3 %.
Cracks that breathe with the response are stepped by `breathing_steps`, their switchings located.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from symrotor.progress import stage, stepping_bar
from symrotor.transient import native_steps
from symrotor.transient.breathing_steps import breathing_run
from symrotor.transient.forcing import Forcing
from symrotor.transient.gauss_legendre import (
    GAUSS_C,
    acceleration_matrix,
    advance,
    affine_steps,
    coefficients,
)
from symrotor.transient.varying_system import TimeVarying

H_OMEGA = 0.1  # max (step x reference frequency): Gauss-Legendre phase error 2e-8 per radian there


def substeps(dt: float, w_ref: float) -> int:
    return max(1, int(np.ceil(dt * w_ref / H_OMEGA)))


def _stage_solver(stages: list[tuple], h: float, constant: bool) -> Callable[[np.ndarray], np.ndarray]:
    """Solves of the stage-acceleration system of one step, `stages` = [(M, Cs, K) at t + c_i h]:
    dense (factorized when `constant`, to serve every step), or sparse (constant matrices:
    assembled sparse and factorized once with SuperLU)."""
    if sps.issparse(stages[0][0]):
        if not constant:
            raise ValueError("sparse matrices are stepped only when they are constant")
        hA, h2A2 = coefficients(h)
        rows = [[hA[i, j] * Cs + h2A2[i, j] * K for j in range(2)] for i, (_, Cs, K) in enumerate(stages)]
        for i, (M, _, _) in enumerate(stages):
            rows[i][i] = rows[i][i] + M
        return spla.splu(sps.bmat(rows, format="csc")).solve
    big = acceleration_matrix(*(np.stack(x) for x in zip(*stages, strict=True)), h)
    if constant:
        factors = sla.lu_factor(big)
        return lambda r: sla.lu_solve(factors, r)
    return lambda r: np.linalg.solve(big, r)


def start_step(dt: float, band: float, t_end: float) -> float:
    """The first step [s] of the halving: the largest dt 2^j (j <= MAX_STRIDE_LOG) with
    h * band <= H_BAND that leaves at least MIN_STEPS steps; `band` [rad/s] the highest frequency
    the response must carry."""
    h = dt * 2.0**MAX_STRIDE_LOG
    while h > dt / 2**20 and (h * band > H_BAND or h > t_end / MIN_STEPS):
        h /= 2
    return h


@dataclass(frozen=True)
class Halved:
    """The outcome of step halving: the run at step h, the run at 2 h it was compared with, and
    their change, the error estimate: it bounds the coarser run, and the finer one returned is
    usually about 15x better (order 4), but not when a step spans many periods of a mode
    the response carries, so the bound is what is reported."""

    fine: np.ndarray
    coarse: np.ndarray
    h: float
    estimate: float


def halved(
    run: Callable[[float], np.ndarray],
    change: Callable[[np.ndarray, np.ndarray], float],
    tol: float,
    h0: float,
    h_min: float,
    coarse: np.ndarray | None = None,
) -> Halved:
    """Step halving: run(h) is compared with run(2 h) (at every sample; the coarser run costs
    half, or is given as `coarse`); while the change exceeds tol and h > h_min the step is
    halved and compared with the last (`Halved.estimate`: the last change)."""
    h = h0
    stage(f"steps of {h:.3g} s")
    e = run(h)
    c = coarse if coarse is not None else run(2 * h)
    est = change(c, e) if len(e) > 2 else 0.0
    while est > tol and h / 2 >= h_min * (1 - 1e-12):
        stage(f"steps of {h / 2:.3g} s (change {est:.2g} at {h:.3g} s)")
        c, e, h = e, run(h / 2), h / 2
        est = change(c, e)
    return Halved(e, c, h, est)


def run_steps(
    tv: TimeVarying,
    force: Callable[[np.ndarray], np.ndarray],
    t: np.ndarray,
    x0: np.ndarray,
    h: float,
    displacements: np.ndarray | None = None,
) -> np.ndarray:
    """Displacements (len(t), n) at the uniform sample times t of M(t) y'' + Cs(t) y' + K(t) y =
    force(t) (the parts of `tv`, full order or projected) by Gauss-Legendre steps of h [s],
    x0 = [y0; y0'].

    h = dt / m: m steps per sample interval. h = k dt: a step spans k samples, and the samples
    between step points are the cubic Hermite interpolant of y and y' (error (w h)^4 / 384 of
    a component at w; the step halving compares at every sample, so it is in the estimate).
    A system that does not depend on its state is stepped by the compiled stepper up to
    NATIVE_MAX coordinates (`native_steps`), else in batches (`batched_steps`) up to BATCH_MAX,
    else one step at a time; response-driven breathing by `breathing_steps` (the laws reading
    the free-DOF displacements `displacements` @ y, default y itself)."""
    n = len(x0) // 2
    dt = float(t[1] - t[0])
    if h <= dt * (1 + 1e-9):
        grid, m = t, max(1, int(round(dt / h)))
    else:
        k = int(round(h / dt))
        grid, m = t[0] + np.arange(-(-(len(t) - 1) // k) + 1) * (k * dt), 1
    if tv.state_dependent:
        X = breathing_run(tv, force, grid, x0, m, displacements)
    elif tv.varying.any() and n <= native_steps.NATIVE_MAX and native_steps.available():
        X = native_run(tv, force, grid, x0, m)
    elif n <= BATCH_MAX:
        X = batched_steps(tv, force, grid, x0, m)
    else:
        X = gauss_legendre_full(lambda time, _y: tv.matrices(time), force, grid, x0, m, states=True)
    return X[:, :n] if grid is t else hermite(grid, X, t)


BATCH_MAX = 56  # coordinates up to which batched step maps beat solving each step (measured, Jeffcott run-up)
H_BAND = 0.5  # first step: h * (highest frequency carried) <= this (Gauss-Legendre phase error 1.4e-5 per radian)
MAX_STRIDE_LOG = 3  # a first step spans at most 2^3 samples
MIN_STEPS = 8


def native_run(tv: TimeVarying, force: Callable[[np.ndarray], np.ndarray], grid: np.ndarray, x0: np.ndarray, m: int):
    """States (len(grid), 2n) by the compiled stepper, m steps per grid interval."""
    h = float(grid[1] - grid[0]) / m
    tau = (grid[:-1, None, None] + (np.arange(m)[None, :, None] + np.array(GAUSS_C)[None, None, :]) * h).ravel()
    after = native_steps.steps(tv, force(tau), tau, h, x0)
    return np.vstack([x0[None, :], after[m - 1 :: m]])


def hermite(grid: np.ndarray, X: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Displacements at times t from states X = [y, y'] (len(grid), 2n) on a uniform grid, by
    cubic Hermite interpolation on each interval."""
    n = X.shape[1] // 2
    H = float(grid[1] - grid[0])
    i = np.clip(((t - grid[0]) / H).astype(int), 0, len(grid) - 2)
    s = ((t - grid[i]) / H)[:, None]
    s2, s3 = s * s, s * s * s
    y0, v0, y1, v1 = X[i, :n], X[i, n:], X[i + 1, :n], X[i + 1, n:]
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * H * v0 + (3 * s2 - 2 * s3) * y1 + (s3 - s2) * H * v1


def full_time_varying(tv: TimeVarying, forcing: Forcing, t: np.ndarray, x0: np.ndarray, m: int) -> np.ndarray:
    """Displacements (len(t), n_free), x0 = [e0; v0], by m Gauss-Legendre steps per sample."""
    free = tv.system.free
    force = lambda times: forcing.at(times)[:, free]  # noqa: E731
    return run_steps(tv, force, t, x0, float(t[1] - t[0]) / m)


def gauss_legendre_full(
    matrices: Callable[[float, np.ndarray], tuple],
    force: Callable[[np.ndarray], np.ndarray],
    t: np.ndarray,
    x0: np.ndarray,
    m: int,
    constant: bool = False,
    states: bool = False,
) -> np.ndarray:
    """Displacements (len(t), n) (`states`: [e, e'] (len(t), 2n)) by m Gauss-Legendre steps per
    sample of M e'' + Cs e' + K e = F, one step at a time: `matrices(t, e) -> (M, Cs, K)` dense,
    or sparse when `constant` (factorized once), `force(times) -> (len(times), n)`.

    The stage slopes of e are eliminated (k_e,i = v + h sum_j a_ij k_v,j), leaving one 2n
    system for the stage accelerations k_v,i:
        sum_j [delta_ij M_i + h a_ij Cs_i + h^2 (a^2)_ij K_i] k_v,j = F_i - Cs_i v - K_i (e + c_i h v),
    with M_i, Cs_i, K_i, F_i at t + c_i h."""
    n = len(x0) // 2
    h = float(t[1] - t[0]) / m
    e, v = x0[:n].astype(float).copy(), x0[n:].astype(float).copy()
    out = np.empty((len(t), 2 * n if states else n))
    out[0] = x0 if states else e
    rhs = np.empty(2 * n)
    c = np.array(GAUSS_C)
    solve = None
    bar = stepping_bar(len(t) - 1)
    for k in range(1, len(t)):
        bar.update()
        forces = force(t[k - 1] + (np.arange(m)[:, None] + c[None, :]).ravel() * h).reshape(m, 2, n)
        for j in range(m):
            t0 = t[k - 1] + j * h
            stages = [matrices(t0 + ci * h, e) for ci in GAUSS_C]
            if solve is None or not constant:
                solve = _stage_solver(stages, h, constant)
            for i, (ci, (_, Cs, K)) in enumerate(zip(GAUSS_C, stages, strict=True)):
                rhs[i * n : (i + 1) * n] = forces[j, i] - Cs @ v - K @ (e + ci * h * v)
            de, dv = advance(h, n, solve(rhs)[:, None])
            e, v = e + h * v + de[:, 0], v + dv[:, 0]
        out[k] = np.concatenate([e, v]) if states else e
    bar.close()
    return out


CHUNK_BYTES = 32 * 1024**2  # working memory of one batch of step matrices


def batched_steps(
    tv: TimeVarying, force: Callable[[np.ndarray], np.ndarray], t: np.ndarray, x0: np.ndarray, m: int
) -> np.ndarray:
    """States [y, y'] (len(t), 2n) when the system does not depend on its state: the matrices of
    every step are formed, factorized and turned into affine maps in batches (`affine_steps`),
    the m substeps of each sample composed in batch (Psi = S_m ... S_1), leaving one 2n x 2n
    product per sample for the sequential recurrence. A constant system is factorized once."""
    n = len(x0) // 2
    h = float(t[1] - t[0]) / m
    c = np.array(GAUSS_C)
    X = np.empty((len(t), 2 * n))
    X[0] = x = x0.astype(float)
    if not tv.varying.any():
        mats = [np.broadcast_to(Xc, (1, 2, n, n)) for Xc in tv.constant]
        S, _ = affine_steps(*mats, None, h)
        unit = np.eye(2 * n).reshape(1, 2 * n, 2 * n)  # the load map, column by column
        B = acceleration_matrix(*mats, h)
        H = np.concatenate(advance(h, n, np.linalg.solve(B[0], unit[0])), axis=0)
        S = S[0]
    per_step = (2 * n) * (4 * n + 1) * 8 * 3 + 6 * n * n * 8
    chunk = max(1, min(len(t) - 1, CHUNK_BYTES // max(m * per_step, 1)))
    for k0 in range(1, len(t), chunk):
        ks = np.arange(k0, min(k0 + chunk, len(t)))
        tau = (t[ks - 1][:, None, None] + (np.arange(m)[None, :, None] + c[None, None, :]) * h).ravel()
        F = force(tau).reshape(len(ks), m, 2 * n)
        if tv.varying.any():
            M, Cs, K = (Y.reshape(len(ks) * m, 2, n, n) for Y in tv.matrices_many(tau))
            Sj, sj = affine_steps(M, Cs, K, F.reshape(len(ks) * m, 2, n), h)
            Sj, sj = Sj.reshape(len(ks), m, 2 * n, 2 * n), sj.reshape(len(ks), m, 2 * n)
            Psi, g = Sj[:, 0], sj[:, 0]
            for j in range(1, m):
                Psi = Sj[:, j] @ Psi
                g = np.einsum("spq,sq->sp", Sj[:, j], g) + sj[:, j]
        else:  # one map: S^m, and the loads' part composed per sample
            Psi = np.broadcast_to(np.linalg.matrix_power(S, m), (len(ks), 2 * n, 2 * n))
            sj = F @ H.T
            g = sj[:, 0]
            for j in range(1, m):
                g = g @ S.T + sj[:, j]
        for i in range(len(ks)):
            x = Psi[i] @ x + g[i]
            X[ks[i]] = x
    return X
