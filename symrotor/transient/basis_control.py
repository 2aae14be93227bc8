"""Reduced models controlled by an error, not a mode count.

A reduced response on N complex coordinates (lowest |lambda| first, whole conjugate pairs) is
compared with the response on a wider basis N' = N + max(8, N/2); the relative change of the
displacement histories (per DOF kind, the largest) is the a-posteriori error estimate. The
basis widens until the estimate meets the tolerance; the wider response is returned (the
estimate bounds the narrower one, so it is conservative for the one returned).

Only the modes kept and those of the comparison are computed: `Spectrum` factorizes the
shifted pencil once and asks Arnoldi for more pairs only when a wider basis needs them.
The static (residual-flexibility) correction adds the truncated modes' quasi-static part of
the constant and harmonic loads; the full static solutions it needs are computed once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps

from symrotor.analysis.eigensolve import (
    DENSE_FRACTION,
    DENSE_MAX,
    DENSE_STATES,
    EigenError,
    ShiftInvert,
    checked,
    dense,
)
from symrotor.analysis.modal import SHIFT, Eigen, finish, rigid_count
from symrotor.analysis.state import state_matrices
from symrotor.analysis.static import solve_static
from symrotor.assembly import NDN, System
from symrotor.model import InputError
from symrotor.spec import dof_position
from symrotor.transient.forcing import Forcing
from symrotor.transient.lti import initial_state, state_force
from symrotor.transient.reduce import ModalBasis, modal_response, select

DEFAULT_TOL = 0.01
BAND_FACTOR = 3.0  # keep at least every mode with |lambda| <= 3 x the highest forcing frequency
MIN_COORDS = 8


def check_tol(tol: float) -> float:
    if not (np.isfinite(tol) and 0 < tol < 0.5):
        raise InputError("tol", f"{tol}", "must be in (0, 0.5)")
    return float(tol)


@dataclass
class Spectrum:
    """The lowest eigenpairs (with left vectors) of one state pencil, computed on demand."""

    A: sps.csr_matrix
    B: sps.csr_matrix
    n_rigid: int
    eig: Eigen | None = None
    complete: bool = False  # every eigenpair is in `eig`
    _si: ShiftInvert | None = field(default=None, repr=False)

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    def lowest(self, count: int) -> Eigen:
        """At least `count` eigenpairs beyond the rigid-body ones (all, when there are fewer)."""
        if self.eig is not None and (self.complete or len(self.eig.lam) >= count):
            return self.eig
        n = self.n_states
        k = 2 * count + self.n_rigid + 8  # twice what is asked: the next widening is usually free
        if n <= DENSE_STATES or (k >= DENSE_FRACTION * n and n <= DENSE_MAX):
            lam, R, L = dense(self.A, self.B)
            ok = checked(self.A, self.B, lam, R, L, left=True)
            self.complete = True
        else:
            if self._si is None:
                self._si = ShiftInvert(self.A, self.B, SHIFT)
            k = min(k, n - 2)
            lam, R, L = self._si.eigs(k, left=True)
            self.complete = k == n - 2
            ok = checked(self.A, self.B, lam, R, L, left=True)
        if not ok.all():
            raise EigenError(f"{int((~ok).sum())} eigenpairs of the reduced basis fail the residual check")
        self.eig = finish(lam, R, L, self.A, self.B, self.n_rigid, left=True)
        return self.eig


def relative_change(a: np.ndarray, b: np.ndarray, free: np.ndarray) -> float:
    """Relative L2 change ||a - b|| / ||b|| of (nt, n_free) displacement histories, the larger
    of the lateral one (v and w together, as the orbit) and the torsional one (phi); a kind with
    no response is skipped. The section slopes (beta, gamma) are left out: they converge an
    order slower under truncation and are not what a response is read for."""
    kinds = free % NDN
    groups = [np.isin(kinds, [dof_position("v"), dof_position("w")]), kinds == dof_position("phi")]
    errs = []
    for cols in groups:
        nb = float(np.linalg.norm(b[:, cols])) if cols.any() else 0.0
        if nb > 0:
            errs.append(float(np.linalg.norm(a[:, cols] - b[:, cols])) / nb)
    return max(errs, default=0.0)


def content_order(eig: Eigen, nf: int, u0: np.ndarray, g: np.ndarray, harmonics: list) -> np.ndarray:
    """Indices of `eig` by decreasing modal content of the response: the displacement norm of each
    mode times the amplitude of its coordinate, |u0| (initial state, impulses) + |g / lam| (constant
    load) + sum |g_h / (i w - lam)| (harmonics). Lowest |lambda| breaks ties."""
    lam = eig.lam
    amp = np.abs(u0) + np.abs(g / lam)
    for gh, w in harmonics:
        amp = amp + np.abs(gh / (1j * w - lam))
    content = np.linalg.norm(eig.R[nf:], axis=0) * amp
    return np.lexsort((np.abs(lam), -np.round(content / max(content.max(), 1e-300), 12)))


@dataclass(frozen=True)
class StaticParts:
    """Full-model static solutions (free DOFs) of the constant load and of each harmonic's real
    and imaginary parts: what the residual-flexibility correction subtracts the modal part from."""

    constant: np.ndarray | None
    harmonics: list[tuple[np.ndarray, float]]

    @staticmethod
    def of(system: System, forcing: Forcing) -> StaticParts:
        def solve(q: np.ndarray) -> np.ndarray:
            return solve_static(system, q)[system.free]

        c = solve(forcing.constant) if np.any(forcing.constant) else None
        h = [(solve(q.real) + 1j * solve(q.imag), w) for q, w in forcing.harmonics if np.any(q)]
        return StaticParts(c, h)


def corrected(system: System, basis: ModalBasis, parts: StaticParts, forcing: Forcing, t: np.ndarray) -> np.ndarray:
    """Quasi-static contribution of the truncated modes, (len(t), n_free): D f(t) with
    D = K^-1 - R diag(-1/lam) L^T, applied once per load part (D is linear), not per sample."""
    nf = len(system.free)

    def modal_static(q: np.ndarray) -> np.ndarray:
        return basis.expand(-basis.reduce_vector(state_force(system, q)) / basis.lam)[nf:]

    out = np.zeros((len(t), nf))
    if parts.constant is not None:
        out += (parts.constant - modal_static(forcing.constant))[None, :]
    harm = [(q, w) for q, w in forcing.harmonics if np.any(q)]
    for (q, w), (xs, _) in zip(harm, parts.harmonics, strict=True):
        rh = xs - (modal_static(q.real) + 1j * modal_static(q.imag))
        out += np.real(np.exp(1j * w * t)[:, None] * rh[None, :])
    return out


@dataclass(frozen=True)
class Controlled:
    e: np.ndarray  # (nt, n_free) displacements
    v: np.ndarray  # (nt, n_free) velocities
    size: int  # complex coordinates kept
    error_estimate: float
    widenings: int


def wider(n: int) -> int:
    return n + max(MIN_COORDS, n // 2)


def reduced_response(system: System, forcing: Forcing, t: np.ndarray, speed: float, tol: float = DEFAULT_TOL,
                     modes: int | None = None, correction: bool = True) -> Controlled:  # fmt: skip
    """Complex modal response on the fewest coordinates whose a-posteriori error estimate is at
    most `tol` (or exactly `modes` coordinates, with the estimate reported); InputError naming
    the tolerance reached when no basis meets it.

    The basis holds every mode inside the forcing band (|lambda| <= BAND_FACTOR x the highest
    forcing frequency) and then the modes of largest content (`content_order`)."""
    tol = check_tol(tol)
    nf = len(system.free)
    A, B = state_matrices(system, speed)
    spec = Spectrum(A, B, rigid_count(system))
    Aq0 = A @ initial_state(system, forcing)
    fc = state_force(system, forcing.constant)
    fh = [(state_force(system, h), om) for h, om in forcing.harmonics if om != 0]
    parts = StaticParts.of(system, forcing) if correction else None
    band = BAND_FACTOR * forcing.max_frequency

    def ranked(n: int) -> tuple[Eigen, np.ndarray]:
        eig = spec.lowest(n)
        gh = [(eig.L.T @ f, w) for f, w in fh]
        order = content_order(eig, nf, eig.L.T @ Aq0, eig.L.T @ fc, gh)
        inside = np.abs(eig.lam[order]) <= band
        return eig, np.concatenate([order[inside], order[~inside]])

    def solve(n: int) -> tuple[ModalBasis, np.ndarray]:
        eig, order = ranked(n)
        basis = select(eig, indices=list(order[: min(n, len(order))]))
        q = modal_response(basis, fc, fh, basis.reduce_vector(Aq0), t)
        if parts is not None:
            q[:, nf:] += corrected(system, basis, parts, forcing, t)
        return basis, q

    if modes is not None:
        basis, q = solve(modes)
        _, q_wide = solve(wider(basis.size))
        est = relative_change(q[:, nf:], q_wide[:, nf:], system.free)
        return Controlled(q[:, nf:], q[:, :nf], basis.size, est, 0)
    n = MIN_COORDS
    while True:  # every mode inside the forcing band
        eig = spec.lowest(n)
        inside = int(np.sum(np.abs(eig.lam) <= band))
        if inside < len(eig.lam) or spec.complete:
            n = max(n, inside)
            break
        n = 2 * n
    basis, q = solve(n)
    for widenings in range(64):
        wide, q_wide = solve(wider(basis.size))
        est = relative_change(q[:, nf:], q_wide[:, nf:], system.free)
        if est <= tol or wide.size == basis.size:
            return Controlled(q_wide[:, nf:], q_wide[:, :nf], wide.size, est, widenings)
        basis, q = wide, q_wide
    raise InputError("tol", f"{tol:g}", f"the reduced basis reaches only {est:.2g} with {basis.size} coordinates; "
                     "use --method full or a larger --tol")  # fmt: skip
