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

import numpy as np

from symrotor.assemble import NDN, System, assemble_system, element_free_positions
from symrotor.model import Rotor

N_SAMPLES = 5  # harmonics 0, 2 theta, 4 theta


@dataclass(frozen=True)
class AngleSeries:
    """Dense free-DOF matrices as a trigonometric series in theta: X = sum c_k(theta) X_k."""

    coeffs: np.ndarray  # (5, n, n): [a0, a1, b1, a2, b2]

    def at(self, theta: float) -> np.ndarray:
        c = self.coeffs
        return c[0] + c[1] * np.cos(2 * theta) + c[2] * np.sin(2 * theta) + c[3] * np.cos(4 * theta) + c[4] * np.sin(4 * theta)

    @staticmethod
    def from_samples(samples: list[np.ndarray]) -> AngleSeries:
        th = np.arange(N_SAMPLES) * np.pi / N_SAMPLES
        basis = np.stack([np.ones(N_SAMPLES), np.cos(2 * th), np.sin(2 * th), np.cos(4 * th), np.sin(4 * th)], axis=1)
        S = np.stack(samples)  # (5, n, n)
        coef = np.linalg.solve(basis, S.reshape(N_SAMPLES, -1)).reshape(S.shape)
        return AngleSeries(coef)


@dataclass(frozen=True)
class TimeVarying:
    """Everything needed to evaluate M(t), Cs(t), K(t) on the free DOFs.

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

    @property
    def mean(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M, Cs, K) averaged over a turn (the crack's angle, when it turns; M_e averages out):
        the system whose modes span the reduced model."""
        if self.rotating:
            return self.M.coeffs[0], self.speed * self.G.coeffs[0] + self.C, self.K.coeffs[0]
        return self.M.at(0.0), self.speed * self.G.at(0.0) + self.C, self.K.at(0.0)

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

    def matrices(self, t: float, e: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M(t), Cs(t) = W G + C + M'(t), K(t)) dense on the free DOFs."""
        th = self.offset(t)
        W = self.speed
        c, s = np.cos(W * t), np.sin(W * t)
        M = self.M.at(th) + 2 * (self.Me_cos * c + self.Me_sin * s)
        Mdot = 2 * W * (-self.Me_cos * s + self.Me_sin * c)
        if self.rotating:
            h = 1e-6
            Mdot = Mdot + (self.M.at(th + h) - self.M.at(th - h)) / (2 * h) * W
        K = self.K.at(th)
        if self.K_uncracked is not None and self.model != "open":
            K = self.K_uncracked + self.open_fraction(t, e) * (K - self.K_uncracked)
        return M, W * self.G.at(th) + self.C + Mdot, K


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
        crack_dofs = np.array([where.get(a, -1) for a in (3, 3 + NDN, 2, 2 + NDN)])  # gamma1, gamma2, beta1, beta2
    theta_abs = np.deg2rad(rotor.crack[0].angle) if rotor.crack else 0.0
    return TimeVarying(base, speed, series["M"], series["G"], series["K"], K_u, dense(base.Me_cos),
                       dense(base.Me_sin), dense(base.C), rotating, model, theta_abs, crack_dofs)  # fmt: skip
