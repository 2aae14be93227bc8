"""Ritz bases for the time-varying rotor: the mean system's modes plus the static shapes that
its time-varying parts and its loads need.

The modes of the mean system decouple only the mean system. A crack that turns or breathes
changes the matrices of one element, so its parametric force -dK(t) e acts on that element's
DOFs alone; it excites every mode quasi-statically, and modes alone converge slowly on the
local kink it makes (measured on the Jeffcott run-up of tests/data: 16 complex modes leave
the motion about the sag 8 % off, 40 leave 0.9 %). The static responses to unit loads on
those DOFs (attachment modes, as in component mode synthesis: Craig & Bampton 1968; Dickens
& Wilson's modal truncation augmentation) make the quasi-static part exact: K(t) e = F with
K(t) = K_mean + dK(t) gives e = K_mean^-1 F - K_mean^-1 dK(t) e, in the span of the load's
static shape and the attachments. With them, 8 modes leave 1.2 % and 16 leave 0.14 %.

The basis, M-orthonormalized, holds:
  - the lowest undamped modes of the mean system (K_s, M) (K_s the symmetric part);
  - the static shapes K^-1 f of the loads (constant, harmonic, rotating unbalance, impulse);
  - the initial displacement and velocity, so the initial state is represented exactly;
  - attachment shapes K^-1 E_r on the rows r of every local time-varying part (cracked
    elements, bearings; at most LOCAL_ROWS rows);
  - for the distributed time-varying parts X in M or K (mass eccentricity), the static
    responses K^-1 X V to them of the kept modes V (the first-order change of the modes).
The full-order matrices are projected on it (`TimeVarying.projected`) and the reduced system
is stepped like the full one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from symrotor.transient.forcing import Forcing
from symrotor.transient.varying_system import GYROSCOPIC_PART, TimeVarying

MIN_MODES = 4
LOCAL_ROWS = 12  # a time-varying part acting on at most this many DOFs gets attachment shapes
DROP = 1e-12  # Gram eigenvalues below this fraction of the largest: dependent directions


@dataclass(frozen=True)
class VaryingBasis:
    """e = T y on the free DOFs, T (n_free, N) M-orthonormal; the first `n_modes` directions
    are spanned by modes, the rest by static shapes."""

    T: np.ndarray
    n_modes: int
    n_shapes: int

    @property
    def size(self) -> int:
        """First-order coordinates: y and y'."""
        return 2 * self.T.shape[1]

    def coordinates(self, x: np.ndarray, M: np.ndarray) -> np.ndarray:
        """[y; y'] of the free-DOF state x = [e; e'] (M-orthogonal projection)."""
        n = self.T.shape[0]
        TM = self.T.T @ M
        return np.concatenate([TM @ x[:n], TM @ x[n:]])


@dataclass
class Ladder:
    """The bases of growing mode count for one time-varying system and its loads."""

    M: np.ndarray  # mean mass, free DOFs
    Ks: np.ndarray  # symmetric part of the mean stiffness
    K_lu: tuple  # factorization of the (slightly shifted) mean stiffness
    shapes: np.ndarray  # (n, s) static shapes (loads, initial state, attachments)
    distributed: list[np.ndarray]  # time-varying parts that need the modes' static responses
    omega: np.ndarray | None = None  # undamped frequencies of the modes computed [rad/s]
    modes: np.ndarray | None = None

    @staticmethod
    def of(tv: TimeVarying, forcing: Forcing, x0: np.ndarray, static_shapes: bool = True) -> Ladder:
        """From the system `tv`, its loads and its initial state x0 = [e0; e0'] (free DOFs).
        `static_shapes=False`: modes only (the uncorrected reduction)."""
        M, _, K = tv.mean
        n = len(M)
        Ks = 0.5 * (K + K.T)
        shift = 1e-10 * np.abs(np.diag(K)).max() / max(np.abs(np.diag(M)).max(), 1e-300)  # K may be singular
        K_lu = sla.lu_factor(K + shift * M)
        free = tv.system.free
        ladder = Ladder(M, Ks, K_lu, np.zeros((n, 0)), [])
        if not static_shapes:
            return ladder
        loads = [forcing.constant, forcing.impulse]
        loads += [x for q, _ in forcing.harmonics for x in (q.real, q.imag)]
        loads += list(forcing.rotating or ())
        rows, distributed = set(), []
        for j in np.flatnonzero(tv.varying.any(axis=0)):
            X = tv.parts[j]
            r = np.flatnonzero(np.abs(X).sum(axis=1) + np.abs(X).sum(axis=0))
            if len(r) <= LOCAL_ROWS:
                rows.update(r.tolist())
            elif j != GYROSCOPIC_PART and (tv.varying[0, j] or tv.varying[2, j]):
                distributed.append(X)
        E = np.zeros((n, len(rows)))
        E[sorted(rows), np.arange(len(rows))] = 1.0
        F = np.column_stack([f[free] for f in loads if np.any(f)] + [E])
        static = sla.lu_solve(K_lu, F) if F.shape[1] else F
        ladder.shapes = np.column_stack([static, x0[:n], x0[n:]])
        ladder.distributed = distributed
        return ladder

    @property
    def n_free(self) -> int:
        return len(self.M)

    def _modes(self, p: int) -> None:
        if self.modes is None or self.modes.shape[1] < min(p, self.n_free):
            k = min(self.n_free, max(2 * p, p + 8))
            w2, V = sla.eigh(self.Ks, self.M, subset_by_index=[0, k - 1])
            self.omega, self.modes = np.sqrt(np.abs(w2)), V

    def lowest(self) -> float:
        """The mean system's lowest undamped frequency [rad/s] (from the modes computed)."""
        self._modes(1)
        return float(self.omega[0])

    def count(self, p: int) -> int:
        """p, completed so that a degenerate pair (the v and w planes) is not split."""
        self._modes(p + 1)
        p = min(max(p, 1), self.n_free)
        while p < min(len(self.omega), self.n_free) and self.omega[p] <= self.omega[p - 1] * (1 + 1e-6) + 1e-9:
            p += 1
        return p

    def first(self, band: float) -> int:
        """Modes up to the frequency `band` [rad/s], at least MIN_MODES."""
        p = MIN_MODES
        while True:
            self._modes(p)
            inside = int(np.sum(self.omega <= band))
            if inside < len(self.omega) or len(self.omega) == self.n_free:
                return self.count(max(p, inside))
            p *= 2

    def wider(self, p: int) -> int:
        return self.count(p + max(MIN_MODES, p // 2))

    def basis(self, p: int) -> VaryingBasis:
        """The M-orthonormal basis of the lowest p modes and the static shapes."""
        self._modes(p)
        V = self.modes[:, :p]
        enrich = [sla.lu_solve(self.K_lu, X @ V) for X in self.distributed]
        X = np.column_stack([V, self.shapes, *enrich])
        X = X / np.maximum(np.sqrt(np.abs(np.einsum("ij,ij->j", X, self.M @ X))), 1e-300)
        w, U = np.linalg.eigh(X.T @ self.M @ X)
        keep = w > DROP * w.max()
        T = X @ (U[:, keep] / np.sqrt(w[keep]))
        return VaryingBasis(T, p, T.shape[1] - p)


def top_frequency(M: np.ndarray, K: np.ndarray) -> float:
    """The highest undamped frequency [rad/s] of (K_s, M): what a step must resolve."""
    return _undamped_frequency(M, K, len(M) - 1)


def lowest_frequency(M: np.ndarray, K: np.ndarray) -> float:
    """The lowest undamped frequency [rad/s] of (K_s, M) (0 for a free rigid-body motion)."""
    return _undamped_frequency(M, K, 0)


def _undamped_frequency(M: np.ndarray, K: np.ndarray, i: int) -> float:
    w2 = sla.eigh(0.5 * (K + K.T), M, eigvals_only=True, subset_by_index=[i, i])
    return float(np.sqrt(abs(w2[0])))
