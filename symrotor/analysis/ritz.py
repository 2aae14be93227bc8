"""A verified reduced basis for modes at many spin speeds (Campbell diagrams, speed sweeps).

Spin enters the model linearly, M e'' + (C + W G) e' + K e = 0, so one basis serves every
speed: the lowest undamped modes at rest V0 of (K_s, M) (K_s the symmetric part of K), enriched
with the static responses to their gyroscopic and damping forces, (K_s + s M)^-1 G V0 and
(K_s + s M)^-1 C V0 (the first-order change of a mode with speed and damping). M, C, G and K are
projected once; each speed then costs a small dense eigenproblem.

Every Ritz pair is checked in the full model: its backward error (the relative residual
of the quadratic eigenproblem, `backward_error`) must be at most RITZ_TOL. The basis is
enriched with the failing pairs' residual directions (one solve each) and the speed solved
again; after MAX_ENRICH rounds the speed falls back to the exact partial solver. No pair that
fails its check is returned. Measured on the Nelson-McVaugh rotor over 0..4000 rad/s: 16
modes + enrichment (48 vectors) give the lowest 10 frequencies within 7e-8 of the exact ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from symrotor.analysis.complex_blocks import column_norms, sparse_times
from symrotor.analysis.eigensolve import (
    RITZ_SHIFT,
    dense,
    orthonormal,
    symmetric_factor,
    symmetric_part,
    undamped_modes,
)
from symrotor.analysis.modal import Eigen
from symrotor.analysis.state import pencil
from symrotor.assembly import System

RITZ_TOL = 1e-6  # backward error of a Ritz pair in the full model (frequency error ~ its square)
MAX_ENRICH = 3


def unbalanced(mats: tuple, lam: np.ndarray, x: np.ndarray, speed: float) -> np.ndarray:
    """(lam^2 M + lam (C + W G) + K) x per column: the force a trial pair leaves unbalanced."""
    M, C, G, K = mats
    return sparse_times(M, x) * lam**2 + (sparse_times(C, x) + speed * sparse_times(G, x)) * lam + sparse_times(K, x)


def backward_error(mats: tuple, norms: tuple, lam: np.ndarray, x: np.ndarray, speed: float) -> np.ndarray:
    """Relative residual of quadratic eigenpairs (Tisseur 2000, the backward error):
    ||(lam^2 M + lam Cs + K) x|| / ((|lam|^2 ||M|| + |lam| ||Cs|| + ||K||) ||x||), Cs = C + W G."""
    nM, nC, nG, nK = norms
    r = unbalanced(mats, lam, x, speed)
    a = np.abs(lam)
    scale = (a**2 * nM + a * (nC + abs(speed) * nG) + nK) * column_norms(x)
    return column_norms(r) / np.maximum(scale, 1e-300)


@dataclass
class RitzBasis:
    """An orthonormal basis Q (n_free, m) with the free-DOF matrices projected on it."""

    mats: tuple  # sparse M, C, G, K on the free DOFs
    norms: tuple  # their 1-norms
    Q: np.ndarray
    projected: tuple  # Q^T X Q for X in mats
    shifted: object  # factorization of K_s + s M (its `solve` makes enrichment directions)

    @classmethod
    def build(cls, system: System, n_modes: int) -> RitzBasis:
        """A basis for the lowest `n_modes` mode pairs at any speed."""
        mats = tuple(system.reduced(k) for k in ("M", "C", "G", "K"))
        M, C, G, K = mats
        Ks = symmetric_part(K).tocsc()
        lu = symmetric_factor(Ks + RITZ_SHIFT * M)  # K_s may be singular (free torsion)
        V0 = undamped_modes(Ks, M.tocsc(), n_modes + 6, lu)
        Q = orthonormal(np.hstack([V0, lu.solve(np.asarray(G @ V0)), lu.solve(np.asarray(C @ V0))]))
        norms = tuple(float(spla.norm(X, 1)) for X in mats)
        return cls(mats, norms, Q, _project(mats, Q), lu)

    def enrich(self, X: np.ndarray) -> None:
        """Add the directions (K_s + s M)^-1 X (real and imaginary parts) to the basis."""
        Y = self.shifted.solve(np.hstack([X.real, X.imag]))
        Y = Y - self.Q @ (self.Q.T @ Y)
        self.Q = orthonormal(np.hstack([self.Q, Y]))
        self.projected = _project(self.mats, self.Q)

    def eigen(self, speed: float, n_modes: int, n_rigid: int) -> Eigen | None:
        """The lowest `n_modes` Ritz pairs (Im lambda >= 0 and their conjugates) at `speed`
        [rad/s], rigid-body modes removed, as full state vectors [lam x; x]; None when a
        pair fails RITZ_TOL after MAX_ENRICH enrichments."""
        for _ in range(MAX_ENRICH + 1):
            Mr, Cr, Gr, Kr = self.projected
            lam, Y, _ = dense(*pencil(Mr, Cr + speed * Gr, Kr), left=False)
            order = np.argsort(np.abs(lam), kind="stable")
            rigid, rest = order[:n_rigid], order[n_rigid:]
            upper = [i for i in rest if lam[i].imag >= 0][:n_modes]
            x = self.Q @ Y[len(Mr) :, upper]
            err = backward_error(self.mats, self.norms, lam[upper], x, speed)
            if not (err > RITZ_TOL).any():
                lam_u = lam[upper]
                conj = lam_u.imag > 0
                lam_all = np.concatenate([lam_u, lam_u[conj].conj()])
                X = np.hstack([x, x[:, conj].conj()])
                R = np.vstack([X * lam_all[None, :], X])
                order = np.lexsort((-lam_all.imag, np.abs(lam_all.imag)))
                R = R[:, order] / np.linalg.norm(R[:, order], axis=0)
                return Eigen(lam_all[order], R, np.zeros_like(R), len(rigid))
            bad = err > RITZ_TOL
            self.enrich(unbalanced(self.mats, lam[upper][bad], x[:, bad], speed))
        return None


def _project(mats: tuple, Q: np.ndarray) -> tuple:
    return tuple(Q.T @ np.asarray(X @ Q) for X in mats)
