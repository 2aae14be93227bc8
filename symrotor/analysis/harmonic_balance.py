"""Periodic steady states by harmonic balance, with alternating frequency/time evaluation of the
breathing crack, an exact Jacobian and continuation over speed.

At a spin speed W the steady state is e(t) = X g(t) with the real Fourier basis
g = [1, cos W t, sin W t, ..., cos H W t, sin H W t] (X: n_free x (2H + 1)). The residual of
M(t) e'' + Cs(t) e' + K(t, e) e = F(t) is sampled at N = OVERSAMPLE (2H + 1) points of a period
(the alternating frequency/time scheme: the breathing law is evaluated where it is defined, in
time) and projected on g:  R(X) = sum_j r_j g_j^T / N = 0.

K(t, e) = K_fixed(t) + sum_i f_i(theta_i(t), e) dK_i(theta_i(t)) (crack_models). The open
fraction f_i of a response-driven law depends on the four bending DOFs of its element through the
curvatures (kn, kt); the law's closed-form gradient (`symrotor.breathing`, checked against
CasADi's differentiation in the tests) makes the Jacobian exact: dR/dX = sum_j [(K_j + sum_i (dK_i e_j) grad f_i^T) (x) g_j
+ Cs_j (x) g_j' + M_j (x) g_j''] g_j^T / N. Newton's method from the previous speed's solution
(natural continuation) converges quadratically for the smooth laws (`moment`, `cosine`, `open`);
the `switch` law's fraction is a step (its derivative zero almost everywhere), for which Newton
falls back to damped steps and reports its residual.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from symrotor.breathing import curvature_jacobians, curvatures
from symrotor.model import InputError
from symrotor.transient.crack_models import TimeVarying, angle_basis

OVERSAMPLE = 4  # time samples per harmonic unknown (AFT): aliasing of the breathing law below round-off
NEWTON_TOL = 1e-10  # |R| relative to |F| (or to the largest residual term)
MAX_NEWTON = 40


@dataclass(frozen=True)
class HarmonicSolution:
    speed: float  # rad/s
    X: np.ndarray  # (n_free, 2H + 1): coefficients of [1, cos, sin, cos 2, sin 2, ...]
    residual: float  # |R| / scale at the solution
    iterations: int
    converged: bool

    @property
    def harmonics(self) -> int:
        return (self.X.shape[1] - 1) // 2

    def orbit(self, samples: int) -> np.ndarray:
        """Displacements (samples, n_free) at `samples` equally spaced points of a period."""
        return basis(self.harmonics, samples)[0] @ self.X.T

    def order(self, k: int) -> np.ndarray:
        """Complex amplitude A e^{i phase} of order k per free DOF (x ~ A cos(k W t + phase))."""
        if k == 0:
            return self.X[:, 0].astype(complex)
        return self.X[:, 2 * k - 1] - 1j * self.X[:, 2 * k]


def basis(H: int, N: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(g, g', g'' per unit W and W^2): (N, 2H + 1) at the phases 2 pi j / N."""
    ph = 2 * np.pi * np.arange(N) / N
    g, d1, d2 = np.ones((N, 2 * H + 1)), np.zeros((N, 2 * H + 1)), np.zeros((N, 2 * H + 1))
    for k in range(1, H + 1):
        c, s = np.cos(k * ph), np.sin(k * ph)
        g[:, 2 * k - 1], g[:, 2 * k] = c, s
        d1[:, 2 * k - 1], d1[:, 2 * k] = -k * s, k * c
        d2[:, 2 * k - 1], d2[:, 2 * k] = -k * k * c, -k * k * s
    return g, d1, d2


class Balance:
    """The harmonic-balance residual and its Jacobian for one time-varying system and load."""

    def __init__(self, tv: TimeVarying, force, H: int):
        if tv.profile.speed(np.zeros(1))[0] <= 0 or not tv.profile.is_constant:
            raise InputError("speeds", f"{tv.speed:g}", "harmonic balance needs a constant spin speed > 0")
        self.tv, self.H, self.n = tv, H, len(tv.C)
        self.N = OVERSAMPLE * (2 * H + 1)
        W = tv.speed
        self.t = 2 * np.pi / W * np.arange(self.N) / self.N
        g, d1, d2 = basis(H, self.N)
        self.g, self.gd, self.gdd = g, W * d1, W * W * d2
        w = tv.weights_many(self.t, np.zeros((self.N, len(tv.cracks))))  # every crack closed
        self.M = np.einsum("jp,pab->jab", w[:, 0], tv.parts)
        self.Cs = np.einsum("jp,pab->jab", w[:, 1], tv.parts)
        self.K0 = np.einsum("jp,pab->jab", w[:, 2], tv.parts)  # without the cracks' stiffness changes
        th = tv.angles(self.t)
        self.dK = [np.einsum("jm,mab->jab", angle_basis(th[:, i]).T, tv.parts[c.dK]) for i, c in enumerate(tv.cracks)]
        self.theta = th
        self.F = np.stack([force(float(tj)) for tj in self.t])  # (N, n)
        self.scale = max(float(np.abs(self.F).max()), 1e-300)

    def fractions(self, E: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, n_cracks) open fractions on the orbit E (N, n) and their gradients (N, n_cracks, n)."""
        N, nc = len(E), len(self.tv.cracks)
        f, grad = np.ones((N, nc)), np.zeros((N, nc, self.n))
        for i, c in enumerate(self.tv.cracks):
            th = self.theta[:, i]
            idx = np.asarray(c.dofs)
            q = np.stack([E[:, k] if k >= 0 else np.zeros(N) for k in idx], axis=1)  # (N, 4)
            kn, kt = curvatures(th, q)
            f[:, i] = c.law.fraction(th, kn, kt)
            if c.law.gradient is not None:
                df_dkn, df_dkt = c.law.gradient(th, kn, kt)
                dkn, dkt = curvature_jacobians(th)  # (N, 4)
                gq = df_dkn[:, None] * dkn + df_dkt[:, None] * dkt
                for m, k in enumerate(idx):
                    if k >= 0:
                        grad[:, i, k] = gq[:, m]
        return f, grad

    def residual(self, X: np.ndarray, jacobian: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """(R (n, 2H + 1), dR/dX as (n (2H + 1))^2 in the column-major order of X) at X."""
        E, V, A = self.g @ X.T, self.gd @ X.T, self.gdd @ X.T
        f, grad = self.fractions(E)
        K = self.K0 + sum(f[:, i, None, None] * dk for i, dk in enumerate(self.dK))
        r = (
            np.einsum("jab,jb->ja", self.M, A)
            + np.einsum("jab,jb->ja", self.Cs, V)
            + np.einsum("jab,jb->ja", K, E)
            - self.F
        )
        R = r.T @ self.g / self.N
        if not jacobian:
            return R, None
        Je = K.copy()  # d r_j / d e_j
        for i, dk in enumerate(self.dK):
            Je += np.einsum("ja,jb->jab", np.einsum("jab,jb->ja", dk, E), grad[:, i])
        # dR[:, k] / dX[:, l] = sum_j (Je_j g_jl + Cs_j g'_jl + M_j g''_jl) g_jk / N
        J = (
            np.einsum("jab,jl,jk->akbl", Je, self.g, self.g)
            + np.einsum("jab,jl,jk->akbl", self.Cs, self.gd, self.g)
            + np.einsum("jab,jl,jk->akbl", self.M, self.gdd, self.g)
        ) / self.N
        m = self.n * (2 * self.H + 1)
        return R, J.reshape(m, m)

    def solve(self, X0: np.ndarray | None = None) -> tuple[np.ndarray, float, int, bool]:
        """Newton's method (damped when a full step does not reduce |R|) from X0 (default 0)."""
        X = np.zeros((self.n, 2 * self.H + 1)) if X0 is None else X0.copy()
        R, J = self.residual(X)
        norm = float(np.abs(R).max()) / self.scale
        for it in range(1, MAX_NEWTON + 1):
            if norm <= NEWTON_TOL:
                return X, norm, it - 1, True
            step = np.linalg.solve(J, -R.ravel()).reshape(X.shape)
            lam = 1.0
            while lam >= 1 / 64:
                Xn = X + lam * step
                Rn, Jn = self.residual(Xn)
                nn = float(np.abs(Rn).max()) / self.scale
                if nn < norm or lam <= 1 / 64:
                    break
                lam /= 2
            X, R, J, norm = Xn, Rn, Jn, nn
        return X, norm, MAX_NEWTON, norm <= NEWTON_TOL


def balance(tv: TimeVarying, force, H: int, X0: np.ndarray | None = None) -> HarmonicSolution:
    """The harmonic-balance steady state with H harmonics (continuation: pass the previous X)."""
    if H < 1:
        raise InputError("harmonics", str(H), "must be >= 1")
    b = Balance(tv, force, H)
    X, res, it, ok = b.solve(X0)
    return HarmonicSolution(float(tv.speed), X, res, it, ok)
