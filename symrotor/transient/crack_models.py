"""Time-varying system matrices: the eccentricity coupling M_e(t), cracks that turn with the
shaft, and breathing cracks.

A crack at angle theta enters the cracked element through cos and sin of theta to the fourth
degree at most (the gyroscopic matrix is quartic, mass and stiffness quadratic), so each
global matrix is exactly X(theta) = sum_k a_k cos(2k theta) + b_k sin(2k theta), k <= 2.
It is sampled at five angles and rebuilt exactly at any angle.

Breathing (stiffness only; mass keeps the open-crack value):
  open   — always open (the paper's model);
  cosine — K = K_u + f (K_c(theta) - K_u), f = (1 + cos theta(t)) / 2: fully open when the
           crack faces +Y (theta = 0), closed at 180 deg (Mayes & Davies' weight-dominated
           breathing);
  switch — f = 1 while the crack element's mean curvature along the crack direction n is
           positive (the crack, on the -n surface, in tension), else 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from symrotor.assembly import NDN, System, assemble_system, element_free_positions
from symrotor.model import Rotor
from symrotor.spec import dof_position

N_SAMPLES = 5  # harmonics 0, 2 theta, 4 theta


def angle_basis(theta: float) -> np.ndarray:
    """[1, cos 2t, sin 2t, cos 4t, sin 4t] at theta [rad] (an array theta: a leading axis of 5)."""
    th = np.asarray(theta, dtype=float)
    return np.stack([np.ones_like(th), np.cos(2 * th), np.sin(2 * th), np.cos(4 * th), np.sin(4 * th)])


def angle_basis_derivative(theta: float) -> np.ndarray:
    """d/d theta of `angle_basis` (exact)."""
    th = np.asarray(theta, dtype=float)
    return np.stack([np.zeros_like(th), -2 * np.sin(2 * th), 2 * np.cos(2 * th), -4 * np.sin(4 * th), 4 * np.cos(4 * th)])


@dataclass(frozen=True)
class AngleSeries:
    """Dense free-DOF matrices as a trigonometric series in theta: X = sum c_k(theta) X_k."""

    coeffs: np.ndarray  # (5, n, n): [a0, a1, b1, a2, b2]

    def at(self, theta: float) -> np.ndarray:
        return np.tensordot(angle_basis(theta), self.coeffs, axes=1)

    @staticmethod
    def from_samples(samples: list[np.ndarray]) -> AngleSeries:
        th = np.arange(N_SAMPLES) * np.pi / N_SAMPLES
        basis = np.stack([angle_basis(x) for x in th])
        S = np.stack(samples)  # (5, n, n)
        coef = np.linalg.solve(basis, S.reshape(N_SAMPLES, -1)).reshape(S.shape)
        return AngleSeries(coef)


# The fixed matrices every time-varying matrix is a weighted sum of (`TimeVarying.parts`):
# M_0..M_4, G_0..G_4, K_0..K_4 (the angle series), Me_cos, Me_sin, C, K_uncracked.
_M, _G, _K = slice(0, 5), slice(5, 10), slice(10, 15)
_ME_COS, _ME_SIN, _C, _KU = 15, 16, 17, 18
N_PARTS = 19


@dataclass(frozen=True)
class TimeVarying:
    """Everything needed to evaluate M(t), Cs(t), K(t) on the free DOFs, each as a weighted
    sum of fixed matrices (`parts`) with scalar weights of time (`weights`), so that a modal
    basis can project the parts once.

    The angle series run in the crack's turn since t = 0 (`offset`); breathing uses the
    crack's absolute angle `theta_abs` + offset.
    """

    system: System  # at the rotor's crack angles (t = 0)
    speed: float
    M: AngleSeries
    G: AngleSeries
    K: AngleSeries
    K_uncracked: np.ndarray | None
    Me_cos: np.ndarray
    Me_sin: np.ndarray
    C: np.ndarray
    rotating: bool
    model: str
    theta_abs: float  # rad, the (first) crack's angle at t = 0
    crack_dofs: np.ndarray | None  # free-DOF positions of gamma1, gamma2, beta1, beta2

    @cached_property
    def parts(self) -> np.ndarray:
        """(N_PARTS, n, n): the fixed matrices of `weights`."""
        ku = self.K_uncracked if self.K_uncracked is not None else np.zeros_like(self.C)
        return np.concatenate([self.M.coeffs, self.G.coeffs, self.K.coeffs,
                               np.stack([self.Me_cos, self.Me_sin, self.C, ku])])  # fmt: skip

    def offset(self, t: float) -> float:
        return self.speed * t if self.rotating else 0.0

    def open_fraction(self, t: float, e: np.ndarray | None) -> float:
        if self.model == "open":
            return 1.0
        th = self.theta_abs + self.offset(t)
        if self.model == "cosine":
            return 0.5 * (1.0 + np.cos(th))
        g1, g2, b1, b2 = (e[i] if i >= 0 else 0.0 for i in self.crack_dofs)
        # psi_n = cos(th) psi_Y + sin(th) psi_Z with psi_Y = gamma, psi_Z = -beta
        curvature = np.cos(th) * (g2 - g1) - np.sin(th) * (b2 - b1)
        return 1.0 if curvature > 0 else 0.0

    @property
    def state_dependent(self) -> bool:
        """True when the breathing follows the response (switch), so weights need the state."""
        return self.K_uncracked is not None and self.model == "switch"

    def weights(self, t: float, e: np.ndarray | None = None) -> np.ndarray:
        """(3, N_PARTS): M(t), Cs(t) = W G + C + M'(t), K(t) as weights of `parts`."""
        f = self.open_fraction(t, e) if self.K_uncracked is not None and self.model != "open" else 1.0
        return self.weights_many(np.array([t]), np.array([f]))[0]

    def weights_many(self, times: np.ndarray, fractions: np.ndarray | None = None) -> np.ndarray:
        """(T, 3, N_PARTS) weights at many times [s]; `fractions` (T,): the crack's open fraction
        (default: from the crack angle; a state-driven law must pass it).

        M = M(theta) + 2 (Me_cos cos W t + Me_sin sin W t); M' is exact: W dM/dtheta from the
        series when the crack turns, plus the eccentricity terms' derivative."""
        t = np.asarray(times, dtype=float)
        th = self.speed * t if self.rotating else np.zeros_like(t)
        W = self.speed
        c, s = np.cos(W * t), np.sin(W * t)
        b = angle_basis(th).T  # (T, 5)
        if fractions is None:
            if self.state_dependent:
                raise ValueError("a state-driven breathing law needs the open fractions")
            fractions = 0.5 * (1.0 + np.cos(self.theta_abs + th)) if self.model == "cosine" else np.ones_like(t)
        f = fractions if self.K_uncracked is not None and self.model != "open" else np.ones_like(t)
        w = np.zeros((len(t), 3, N_PARTS))
        w[:, 0, _M], w[:, 0, _ME_COS], w[:, 0, _ME_SIN] = b, 2 * c, 2 * s
        w[:, 1, _G], w[:, 1, _C], w[:, 1, _ME_COS], w[:, 1, _ME_SIN] = W * b, 1.0, -2 * W * s, 2 * W * c
        if self.rotating:
            w[:, 1, _M] = W * angle_basis_derivative(th).T
        w[:, 2, _K] = f[:, None] * b
        w[:, 2, _KU] = (1.0 - f) if self.K_uncracked is not None else 0.0
        return w

    def mean_weights(self) -> np.ndarray:
        """(3, N_PARTS): (M, Cs, K) averaged over a turn (the crack's angle, when it turns;
        M_e averages out; K of the open crack): the system whose modes span the reduced model."""
        b = np.eye(5)[0] if self.rotating else angle_basis(0.0)
        w = np.zeros((3, N_PARTS))
        w[0, _M], w[1, _G], w[1, _C], w[2, _K] = b, self.speed * b, 1.0, b
        return w

    @property
    def mean(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return tuple(np.tensordot(w, self.parts, axes=1) for w in self.mean_weights())

    @cached_property
    def varying(self) -> np.ndarray:
        """(3, N_PARTS) mask of the weights that change with time (or with the state); the others
        keep their t = 0 values, so their sum is formed once (`constant`)."""
        m = np.zeros((3, N_PARTS), bool)
        if np.any(self.Me_cos) or np.any(self.Me_sin):
            m[:2, [_ME_COS, _ME_SIN]] = True
        if self.rotating:
            m[0, _M] = m[1, _G] = m[1, _M] = m[2, _K] = True
        if self.K_uncracked is not None and self.model != "open":
            m[2, _K] = m[2, _KU] = True
        return m

    @cached_property
    def constant(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The time-invariant parts of (M, Cs, K): the weights outside `varying`, at t = 0."""
        w = np.where(self.varying, 0.0, self.weights(0.0, np.zeros(len(self.C))))
        return tuple(np.tensordot(wr, self.parts, axes=1) for wr in w)

    @cached_property
    def _stacks(self) -> list[tuple[np.ndarray, np.ndarray]]:
        n = len(self.C)
        return [(np.flatnonzero(v), self.parts[v].reshape(-1, n * n)) for v in self.varying]

    def matrices(self, t: float, e: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M(t), Cs(t), K(t)) dense on the free DOFs: the constant parts plus the varying ones."""
        w = self.weights(t, e)
        n = len(self.C)
        return tuple(base + (w[r, idx] @ stack).reshape(n, n) if len(idx) else base
                     for r, (base, (idx, stack)) in enumerate(zip(self.constant, self._stacks, strict=True)))  # fmt: skip


def is_time_varying(rotor: Rotor) -> bool:
    return any(s.eccentricity for s in rotor.shaft) or any(
        c.frame == "rotating" or c.model != "open" for c in rotor.crack
    )


def time_varying(rotor: Rotor, speed: float) -> TimeVarying:
    """Sample the system at five crack angles and collect the time-varying parts."""
    samples = [assemble_system(rotor, np.rad2deg(k * np.pi / N_SAMPLES)) for k in range(N_SAMPLES)]
    base = samples[0]  # offset 0: the rotor as written
    free = base.free
    dense = lambda m: m[free][:, free].toarray()  # noqa: E731
    series = {k: AngleSeries.from_samples([dense(getattr(s, k)) for s in samples]) for k in ("M", "G", "K")}
    rotating = any(c.frame == "rotating" for c in rotor.crack)
    model = rotor.crack[0].model if rotor.crack else "open"
    K_u, crack_dofs = None, None
    if rotor.crack and model != "open":
        K_u = dense(assemble_system(rotor.with_cracks(())).K)
        a_i, f_i = element_free_positions(base, base.disc.crack_element[0])
        where = dict(zip(a_i.tolist(), f_i.tolist(), strict=True))
        g, b = dof_position("gamma"), dof_position("beta")
        crack_dofs = np.array([where.get(a, -1) for a in (g, g + NDN, b, b + NDN)])  # gamma1, gamma2, beta1, beta2
    theta_abs = np.deg2rad(rotor.crack[0].angle) if rotor.crack else 0.0
    return TimeVarying(base, speed, series["M"], series["G"], series["K"], K_u, dense(base.Me_cos),
                       dense(base.Me_sin), dense(base.C), rotating, model, theta_abs, crack_dofs)  # fmt: skip
