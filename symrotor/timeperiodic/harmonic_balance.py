"""Periodic steady states by harmonic balance, with alternating frequency/time evaluation of the
breathing crack, an exact Jacobian and continuation over speed.

At a spin speed W the steady state is e(t) = X g(t) with the real Fourier basis
g = [1, cos W t, sin W t, ..., cos H W t, sin H W t] (X: n_free x (2H + 1)). The residual of
M(t) e'' + Cs(t) e' + K(t, e) e = F(t) is sampled at N = OVERSAMPLE (2H + 1) points of a period
(the alternating frequency/time scheme: the breathing law is evaluated where it is defined, in
time) and projected on g:  R(X) = sum_j r_j g_j^T / N = 0.

K(t, e) = K_fixed(t) + sum_i f_i(theta_i(t), e) dK_i(theta_i(t)) (varying_system). The open
fraction f_i of a response-driven law depends on the four bending DOFs of its element through the
curvatures (kn, kt); the law's closed-form gradient (`symrotor.laws.breathing`, checked against
CasADi's differentiation in the tests) makes the Jacobian exact: dR/dX = sum_j [(K_j + sum_i (dK_i e_j) grad f_i^T) (x) g_j
+ Cs_j (x) g_j' + M_j (x) g_j''] g_j^T / N. Newton's method from the previous speed's solution
(natural continuation) converges quadratically for the smooth laws (`moment`, `cosine`, `open`);
the `switch` law's fraction is a step (its derivative zero almost everywhere), for which Newton
falls back to damped steps and reports its residual.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from symrotor.laws.breathing import curvature_jacobians, curvatures
from symrotor.model import InputError
from symrotor.transient.varying_system import TimeVarying, angle_basis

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
    """The harmonic-balance residual and its Newton steps for one time-varying system and load.

    The system splits into its time-invariant part (Mc, Cc, Kc: `TimeVarying.constant`) and the
    varying parts, which in a cracked rotor touch only the cracks' elements: the DOF set V.
    The invariant part's residual is exact per harmonic, R_k = 1/2 Z_k z_k with
    Z_k = Kc - (k W)^2 Mc + i k W Cc; only the varying parts go through the time samples (AFT).
    A Newton step J d = -R is solved by condensation onto V: with L the invariant operator
    (block diagonal over harmonics, its blocks factorized once) and H = (L^-1)_VV the receptances
    at V, (I + H J_V) d_V = (L^-1 (-R))_V, then d = L^-1 (-R - P_V J_V d_V). The dense work is
    |V| (2H + 1) square, not n (2H + 1); with eccentricity V is every DOF and this is the plain
    dense Newton step."""

    def __init__(self, tv: TimeVarying, force, H: int):
        if tv.profile.speed(np.zeros(1))[0] <= 0 or not tv.profile.is_constant:
            raise InputError("speeds", f"{tv.speed:g}", "harmonic balance needs a constant spin speed > 0")
        self.tv, self.H, self.n = tv, H, len(tv.C)
        self.N = OVERSAMPLE * (2 * H + 1)
        W = self.W = tv.speed
        self.t = 2 * np.pi / W * np.arange(self.N) / self.N
        g, d1, d2 = basis(H, self.N)
        self.g, self.gd, self.gdd = g, W * d1, W * W * d2
        self.Mc, self.Cc, self.Kc = tv.constant
        moving = np.flatnonzero(tv.varying.any(axis=0))
        support = np.zeros(self.n, bool)
        for p in tv.parts[moving]:
            support |= (p != 0).any(axis=0) | (p != 0).any(axis=1)
        self.V = np.flatnonzero(support)
        self.moving = moving
        self.parts_V = tv.parts[moving][:, self.V][:, :, self.V]  # (P, |V|, |V|)
        self.mask = tv.varying[:, moving]  # (3, P): which weights vary
        th = tv.angles(self.t)
        self.theta = th
        self.dK_V = [
            np.einsum("jm,mab->jab", angle_basis(th[:, i]).T, tv.parts[c.dK][:, self.V][:, :, self.V])
            for i, c in enumerate(tv.cracks)
        ]
        self.F = np.stack([force(float(tj)) for tj in self.t])  # (N, n)
        self.Fh = self.F.T @ g / self.N
        self.scale = max(float(np.abs(self.F).max()), 1e-300)
        self.Z = [self.Kc] + [self.Kc - (k * W) ** 2 * self.Mc + 1j * k * W * self.Cc for k in range(1, H + 1)]
        self.factors = [sla.lu_factor(Z) for Z in self.Z]
        self.receptance = self._receptance()

    # ---- the time-invariant part, harmonic by harmonic ------------------------------------------

    def _invariant(self, X: np.ndarray) -> np.ndarray:
        """L(X): the residual of the time-invariant part (n, 2H + 1)."""
        out = np.empty_like(X)
        out[:, 0] = self.Kc @ X[:, 0]
        for k in range(1, self.H + 1):
            r = 0.5 * (self.Z[k] @ (X[:, 2 * k - 1] - 1j * X[:, 2 * k]))
            out[:, 2 * k - 1], out[:, 2 * k] = r.real, -r.imag
        return out

    def _invariant_solve(self, R: np.ndarray) -> np.ndarray:
        """L^-1 R for R (n, 2H + 1)."""
        out = np.empty_like(R)
        out[:, 0] = sla.lu_solve(self.factors[0], R[:, 0])
        for k in range(1, self.H + 1):
            z = 2 * sla.lu_solve(self.factors[k], R[:, 2 * k - 1] - 1j * R[:, 2 * k])
            out[:, 2 * k - 1], out[:, 2 * k] = z.real, -z.imag
        return out

    def _receptance(self) -> np.ndarray:
        """(L^-1)_VV as a (|V| m, |V| m) matrix, m = 2H + 1, in the (DOF, harmonic) order of X_V."""
        nv, m = len(self.V), 2 * self.H + 1
        Hm = np.zeros((nv, m, nv, m))
        unit = np.zeros((self.n, nv))
        unit[self.V, np.arange(nv)] = 1.0
        Hm[:, 0, :, 0] = sla.lu_solve(self.factors[0], unit)[self.V]
        for k in range(1, self.H + 1):
            h = 2 * sla.lu_solve(self.factors[k], unit.astype(complex))[self.V]  # from R_ck = e_b
            c, s = 2 * k - 1, 2 * k
            Hm[:, c, :, c], Hm[:, s, :, c] = h.real, -h.imag
            Hm[:, c, :, s], Hm[:, s, :, s] = h.imag, h.real  # from R_sk = e_b: z = -i h
        return Hm.reshape(nv * m, nv * m)

    # ---- the varying part, in time --------------------------------------------------------------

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

    def _local(self, f: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(dM, dC, dK) on V at the samples (N, |V|, |V|): the varying parts' share."""
        w = self.tv.weights_many(self.t, f)[:, :, self.moving] * self.mask  # (N, 3, P)
        return tuple(np.tensordot(w[:, i], self.parts_V, axes=1) for i in range(3))

    def residual(self, X: np.ndarray, jacobian: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """(R (n, 2H + 1), the varying part's Jacobian on V ((|V| m)^2, X_V's order) or None)."""
        V = self.V
        E = self.g @ X.T  # (N, n): needed in full only by the response-driven fractions
        f, grad = self.fractions(E)
        R = self._invariant(X) - self.Fh
        if not len(V):
            return R, (np.zeros((0, 0)) if jacobian else None)
        XV = X[V]
        EV, VV, AV = self.g @ XV.T, self.gd @ XV.T, self.gdd @ XV.T
        dM, dC, dK = self._local(f)
        q = np.einsum("jab,jb->ja", dM, AV) + np.einsum("jab,jb->ja", dC, VV) + np.einsum("jab,jb->ja", dK, EV)
        R[V] += q.T @ self.g / self.N
        if not jacobian:
            return R, None
        Je = dK.copy()
        for i, dk in enumerate(self.dK_V):
            if self.tv.cracks[i].law.gradient is not None:
                Je += np.einsum("ja,jb->jab", np.einsum("jab,jb->ja", dk, EV), grad[:, i][:, V])
        # d(R_V[a, k]) / d(X_V[b, l]) = sum_j (Je_j[a, b] g_jl + dC_j[a, b] g'_jl + dM_j[a, b] g''_jl) g_jk / N
        nv, m = len(V), 2 * self.H + 1
        J = np.zeros((m, m, nv * nv))
        for A, gl in ((Je, self.g), (dC, self.gd), (dM, self.gdd)):
            if np.any(A):
                J += np.einsum("jk,jl,jp->klp", self.g, gl, A.reshape(self.N, -1), optimize=True)
        J = J.reshape(m, m, nv, nv).transpose(2, 0, 3, 1).reshape(nv * m, nv * m) / self.N
        return R, J

    def newton_step(self, R: np.ndarray, J: np.ndarray) -> np.ndarray:
        """d with L(d) + P_V J d_V = -R, by condensation onto V."""
        V = self.V
        base = self._invariant_solve(-R)
        if not len(V):
            return base
        nv, m = len(V), 2 * self.H + 1
        dV = np.linalg.solve(np.eye(nv * m) + self.receptance @ J, base[V].ravel())
        y = np.zeros_like(R)
        y[V] = (J @ dV).reshape(nv, m)
        return self._invariant_solve(-R - y)

    def solve(self, X0: np.ndarray | None = None) -> tuple[np.ndarray, float, int, bool]:
        """Newton's method (damped when a full step does not reduce |R|) from X0 (default 0)."""
        X = np.zeros((self.n, 2 * self.H + 1)) if X0 is None else X0.copy()
        R, J = self.residual(X)
        norm = float(np.abs(R).max()) / self.scale
        for it in range(1, MAX_NEWTON + 1):
            if norm <= NEWTON_TOL:
                return X, norm, it - 1, True
            step = self.newton_step(R, J)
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
