"""Reduced models controlled by an error, not a mode count.

A reduced response on N complex coordinates (lowest |lambda| first, whole conjugate pairs) is
compared with the response on a wider basis N' = N + max(8, N/2); the relative change of the
displacement histories (per DOF kind, the largest) is the a-posteriori error estimate. The
basis widens until the estimate meets the tolerance; the wider response is returned (the
estimate bounds the narrower one, so it is conservative for the one returned).

Only the modes kept and those of the comparison are computed: `Spectrum` factorizes the
shifted pencil once and asks Arnoldi for more pairs only when a wider basis needs them
(up to REDUCTION_DENSE states every pair comes at once from dense LAPACK, cheaper there, and
each pair is residual-checked when a basis first takes it).
The static (residual-flexibility) correction adds the truncated modes' quasi-static part of
the constant and harmonic loads; the full static solutions it needs are computed once.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sps

from symrotor.analysis.complex_blocks import column_norms
from symrotor.analysis.eigensolve import (
    DENSE_FRACTION,
    DENSE_MAX,
    Adjoint,
    EigenError,
    ResidualCheck,
    ShiftInvert,
    dense_adjoint,
    no_left,
    ritz_first,
    ritz_lowest,
)
from symrotor.analysis.modal import SHIFT, Eigen, finish, rigid_count
from symrotor.analysis.state import state_matrices
from symrotor.analysis.static import solve_static
from symrotor.assembly import NDN, System
from symrotor.model import InputError
from symrotor.progress import stage
from symrotor.spec import dof_position
from symrotor.transient.forcing import Forcing
from symrotor.transient.history import History, LowRank
from symrotor.transient.lti import initial_state, state_force
from symrotor.transient.reduce import ModalBasis, modal_factors, selected

DEFAULT_TOL = 0.01
BAND_FACTOR = 3.0  # keep at least every mode with |lambda| <= 3 x the highest forcing frequency
MIN_COORDS = 8
REDUCTION_DENSE = (
    400  # states up to which a reduction takes every eigenpair at once (the widening usually wants a quarter of them)
)


def check_tol(tol: float) -> float:
    """`tol` as declared in `symrotor.checks.PARAMETERS` (a number in (0, 0.5))."""
    from symrotor.checks import PARAMETERS

    return PARAMETERS["tol"].check(tol, "tol")


@dataclass
class Spectrum:
    """The lowest eigenpairs (with left vectors) of one state pencil, computed on demand.

    The left vectors are read through `project` (L^T v for every pair) and `left` (the columns
    a basis takes): from dense LAPACK, only those columns are formed (l = A^-T conj(y), `Adjoint`),
    and a projection costs one solve with A, not a 2n x 2n product."""

    A: sps.csr_matrix
    B: sps.csr_matrix
    n_rigid: int
    eig: Eigen | None = None  # its L: the left vectors (Arnoldi), or not formed (dense: `left`)
    complete: bool = False  # every eigenpair is in `eig`
    verified: np.ndarray | None = None  # (len(eig.lam),) the pairs that passed the residual check
    _dual: np.ndarray | None = field(default=None, repr=False)  # dense: conj(Y), Y^H R = I
    _adjoint: Adjoint | None = field(default=None, repr=False)
    _si: ShiftInvert | None = field(default=None, repr=False)
    _check: ResidualCheck | None = field(default=None, repr=False)
    lock: threading.RLock = field(default_factory=threading.RLock, repr=False, compare=False)  # one run at a time

    @staticmethod
    def of(system: System, speed: float) -> Spectrum:
        """The spectrum of `system`'s state pencil at `speed` [rad/s], nothing solved yet."""
        A, B = state_matrices(system, speed)
        return Spectrum(sps.csr_matrix(A), sps.csr_matrix(B), rigid_count(system))

    def pairs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool] | None:
        """(lam, R, L, complete) of the pairs solved so far, every left vector formed; None when
        nothing was solved (what a saved model keeps)."""
        with self.lock:
            if self.eig is None:
                return None
            return self.eig.lam, self.eig.R, self.left(np.arange(len(self.eig.lam))), self.complete

    def with_pairs(self, lam: np.ndarray, R: np.ndarray, L: np.ndarray, complete: bool) -> Spectrum:
        """This pencil's spectrum holding the saved pairs (`pairs`) once each passes the
        residual check, right and left, and L^T A R = I holds to PAIRS_CHECK; ValueError naming
        what fails."""
        n, k = self.n_states, len(lam)
        arrays = (lam, R, L)
        if any(a is None or not np.iscomplexobj(a) for a in arrays) or R.shape != (n, k) or L.shape != (n, k):
            raise ValueError(f"expected complex lam (k,), right and left vectors ({n}, k)")
        if not all(np.all(np.isfinite(a)) for a in arrays):
            raise ValueError("the saved pairs are not finite")
        if not self.check.passed(lam, R, L, left=True).all():
            raise ValueError("the saved pairs are not eigenpairs of this rotor at this speed")
        if np.abs(np.einsum("ij,ij->j", L, self.A @ R) - 1).max() > PAIRS_CHECK:
            raise ValueError("the saved left vectors are not normalized to the right ones (L^T A R = I)")
        return replace(
            self,
            eig=Eigen(lam, R, L, self.n_rigid),
            complete=bool(complete) and k == n - self.n_rigid,
            verified=np.ones(k, bool),
            lock=threading.RLock(),
        )

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def check(self) -> ResidualCheck:
        """The pencil prepared once for every residual check of this spectrum."""
        if self._check is None:
            self._check = ResidualCheck(self.A, self.B)
        return self._check

    def lowest(self, count: int) -> Eigen:
        """At least `count` eigenpairs beyond the rigid-body ones (all, when there are fewer)."""
        if self.eig is not None and (self.complete or len(self.eig.lam) >= count):
            return self.eig
        n = self.n_states
        k = 2 * count + self.n_rigid + 8  # twice what is asked: the next widening is usually free
        if n <= REDUCTION_DENSE or (k >= DENSE_FRACTION * n and n <= DENSE_MAX):
            # every pair at once; each is checked when a basis first takes it (`left`). S's left
            # vectors are bi-orthonormalized to R directly: l^T A r = conj(y)^T A^-1 A r = conj(y)^T r
            lam, R, Yc, self._adjoint = dense_adjoint(self.A, self.B)
            dual = finish(lam, R, Yc, None, self.B, self.n_rigid, left=True)
            self._dual = dual.L
            self.eig = replace(dual, L=no_left(dual.R))
            self.complete = True
            self.verified = np.zeros(len(self.eig.lam), bool)
            return self.eig
        k = min(k, n - 2)
        # a large model's lowest pairs: the Ritz path first, as `eigen` takes them (every pair it
        # returns passed the residual check)
        found = ritz_lowest(self.A, self.B, k, left=True) if ritz_first(n, k, SHIFT) else None
        self.complete = False
        if found is None:
            if self._si is None:
                self._si = ShiftInvert(self.A, self.B, SHIFT, check=self.check)
            found = self._si.eigs(k, left=True)
            self.complete = k == n - 2
            ok = self.check.passed(*found, left=True)
            if not ok.all():
                raise EigenError(f"{int((~ok).sum())} eigenpairs of the reduced basis fail the residual check")
        self.eig = finish(*found, self.A, self.B, self.n_rigid, left=True)
        self._dual = None
        self.verified = np.ones(len(self.eig.lam), bool)
        return self.eig

    def project(self, v: np.ndarray) -> np.ndarray:
        """L^T v for every pair of `eig`."""
        if self._dual is None:
            return self.eig.L.T @ v
        return self._dual.T @ self._adjoint.solve(v)

    def left(self, indices: np.ndarray) -> np.ndarray:
        """The left vectors L[:, indices], residual-checked with their right ones on first use
        (EigenError when one fails: no pair that fails its check enters a basis)."""
        L = self.eig.L[:, indices] if self._dual is None else self._adjoint.left(self._dual[:, indices])
        new = ~self.verified[indices]
        if new.any():
            e, idx = self.eig, indices[new]
            ok = self.check.passed(e.lam[idx], e.R[:, idx], L[:, new], left=True)
            if not ok.all():
                raise EigenError(f"{int((~ok).sum())} eigenpairs of the reduced basis fail the residual check")
            self.verified[idx] = True
        return L


PAIRS_CHECK = 1e-8  # a loaded pair's normalization l^T A r = 1


# what an error estimate watches, every group by default: a reduced run writes no column that no
# estimate covers (a narrower `watch` leaves the others out of its output)
GROUPS = {"lateral": ("v", "w"), "slopes": ("beta", "gamma"), "torsion": ("phi",)}


def check_watch(watch: tuple[str, ...] | None) -> tuple[str, ...]:
    """The groups a run watches: `watch` (checked), or every group."""
    if watch is None:
        return tuple(GROUPS)
    if isinstance(watch, str) or not watch or not set(watch) <= set(GROUPS):
        raise InputError(
            "watch",
            ",".join(map(str, watch)) if not isinstance(watch, str) else watch,
            f"expected one or more groups among {', '.join(GROUPS)}",
        )
    return tuple(g for g in GROUPS if g in watch)


def watched_columns(free: np.ndarray, groups: tuple[str, ...]) -> np.ndarray:
    """(n_free,) mask of the free DOFs the `groups` watch (the slopes never)."""
    return np.isin(free % NDN, [dof_position(d) for g in groups for d in GROUPS[g]])


def group_lengths(system: System) -> dict[str, float]:
    """The length [m] that turns each group's motion into a displacement, so that groups of
    different units compare: 1 for the translations, the mean element length for the slopes
    (the deflection they make across an element), the largest outer radius for the twist (the
    surface's displacement)."""
    disc = system.disc
    return {
        "lateral": 1.0,
        "slopes": float(np.mean(np.diff(disc.nodes))),
        "torsion": float(disc.outer.max()) / 2,
    }


def group_changes(
    a: np.ndarray,
    b: np.ndarray,
    free: np.ndarray,
    groups: tuple[str, ...] = tuple(GROUPS),
    about: np.ndarray | None = None,
    lengths: dict[str, float] | None = None,
) -> dict[str, float]:
    """Relative L2 change ||a - b|| / ||b - about|| of (nt, n_free) displacement histories per
    watched group: the largest over the group's DOF kinds, each measured on its own (v and w
    apart, so that a small w is not hidden in a large v); a kind with no response counts 0.
    `about` (n_free,): measure the motion about this state (the initial sag of a run from the
    static state, which would otherwise hide the motion's error; floored at 1e-8 of the whole
    signal). A kind whose motion is below NEGLIGIBLE of its group's largest (w under a load in v
    on an isotropic rotor: round-off of the other plane) is measured on that scale instead; with
    the groups' `lengths` (`group_lengths`), so is a group whose motion, as a displacement, is
    below NEGLIGIBLE of the largest group's (the twist of a rotor that nothing twists)."""
    out = {}
    for g, ks in motion_scales(b, free, groups, about, lengths).items():
        out[g] = max((_norm(a, cols, b) / nb for cols, nb in ks), default=0.0)
    return out


def motion_scales(
    b: np.ndarray,
    free: np.ndarray,
    groups: tuple[str, ...],
    about: np.ndarray | None = None,
    lengths: dict[str, float] | None = None,
) -> dict[str, list[tuple[np.ndarray, float]]]:
    """Per watched group, (columns, norm) of each DOF kind that moves in the history `b`: the
    norm an error of that kind is divided by, with `group_changes`' floors."""
    kinds = {}
    for g in groups:
        kinds[g] = []
        for dof in GROUPS[g]:
            cols = np.flatnonzero(free % NDN == dof_position(dof))
            nb = _norm(b, cols) if len(cols) else 0.0
            if about is not None and nb > 0:
                nb = max(_norm(b, cols, about), 1e-8 * nb)
            kinds[g].append((cols, nb))
    top = {g: max((nb for _, nb in ks), default=0.0) for g, ks in kinds.items()}
    across = 0.0
    if lengths is not None:
        across = NEGLIGIBLE * max((top[g] * lengths[g] for g in groups), default=0.0)
    out = {}
    for g, ks in kinds.items():
        scale = max(NEGLIGIBLE * top[g], across / lengths[g] if lengths is not None else 0.0)
        out[g] = [(cols, max(nb, scale)) for cols, nb in ks if nb > 0]
    return out


# a DOF kind moving less than this fraction of its group's largest kind (the other plane's
# round-off, 1e-10 of the loaded one's) is measured on the group's scale, not its own
NEGLIGIBLE = 1e-6


def relative_change(
    a: np.ndarray,
    b: np.ndarray,
    free: np.ndarray,
    groups: tuple[str, ...] = tuple(GROUPS),
    about: np.ndarray | None = None,
    lengths: dict[str, float] | None = None,
) -> float:
    """The largest of `group_changes`."""
    return max(group_changes(a, b, free, groups, about, lengths).values(), default=0.0)


def _norm(x: History, cols: np.ndarray, minus: History | None = None, rows: int = 256) -> float:
    """||x[:, cols] - minus[..., cols]|| without a copy of the whole history: factored histories
    (and a constant `minus`) from their factors, arrays a block of rows at a time."""
    if isinstance(x, LowRank) and (minus is None or isinstance(minus, LowRank) or minus.ndim == 1):
        d = x.columns(cols)
        if isinstance(minus, LowRank):
            d = d.plus(minus.columns(cols), -1.0)
        elif minus is not None:
            d = d.about(minus[cols])
        return d.norm()
    x, minus = (y.columns(cols) if isinstance(y, LowRank) else y for y in (x, minus))
    total = 0.0
    for r in range(0, len(x), rows):
        blk = _block(x, cols, r, rows)
        if minus is not None:
            blk = blk - (minus[cols] if minus.ndim == 1 else _block(minus, cols, r, rows))
        total += float(np.einsum("ij,ij->", blk, blk))
    return float(np.sqrt(total))


def _block(x: History, cols: np.ndarray, r: int, rows: int) -> np.ndarray:
    """Rows r:r+rows of x[:, cols] (a factored x already restricted to cols)."""
    if isinstance(x, LowRank):
        return x.P[r : r + rows] @ x.Q.T
    return x[r : r + rows] if len(cols) == x.shape[1] else x[r : r + rows, cols]


def amplitudes(eig: Eigen, u0: np.ndarray, g: np.ndarray, harmonics: list) -> np.ndarray:
    """Amplitude of each modal coordinate: |u0| (initial state, impulses) + |g / lam| (constant
    load) + sum |g_h / (i w - lam)| (harmonics)."""
    lam = eig.lam
    amp = np.abs(u0) + np.abs(g / lam)
    for gh, w in harmonics:
        amp = amp + np.abs(gh / (1j * w - lam))
    return amp


def content_order(content: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Indices by decreasing content; lowest |lambda| breaks ties."""
    return np.lexsort((np.abs(lam), -np.round(content / max(content.max(), 1e-300), 12)))


# the content a start may leave out, in tolerances: content overstates a mode's share of the L2
# error (damping shortens the higher modes' transients, the static correction carries their
# quasi-static part): measured 10-30x on the Nelson-McVaugh step, so 3 tol still starts low
CONTENT_SLACK = 3.0
SIGNIFICANT = 1e-10  # a mode whose content is below this fraction of the largest is not excited


def content_size(content: np.ndarray, lam: np.ndarray, tol: float) -> int:
    """The fewest modes, by decreasing content, whose left-out content is at most `tol` of the
    whole in the root-sum-square (the content of a mode is its amplitude times its shape's
    norm: for a step or an initial state, the size of its part of the motion)."""
    c = content[content_order(content, lam)] ** 2
    total = c.sum()
    if total <= 0:
        return 0
    left_out = np.cumsum(c[::-1])[::-1]  # left_out[k]: the content of modes k, k+1, ...
    return int(np.argmax(np.append(left_out, 0.0) <= tol**2 * total))


@dataclass(frozen=True)
class StaticParts:
    """Full-model static solutions (free DOFs) of the constant load and of each harmonic's real
    and imaginary parts: what the residual-flexibility correction subtracts the modal part from."""

    constant: np.ndarray | None
    harmonics: list[tuple[np.ndarray, float]]

    @staticmethod
    def of(solve: Callable[[np.ndarray], np.ndarray], forcing: Forcing) -> StaticParts:
        """`solve(Q)`: the static displacements on the free DOFs under the all-DOF load Q."""
        c = solve(forcing.constant) if np.any(forcing.constant) else None
        h = [(solve(q.real) + 1j * solve(q.imag), w) for q, w in forcing.harmonics if np.any(q)]
        return StaticParts(c, h)


def static_correction(
    system: System,
    basis: ModalBasis,
    parts: StaticParts,
    forcing: Forcing,
    t: np.ndarray,
    rows: np.ndarray | None = None,
) -> LowRank:
    """Quasi-static contribution of the truncated modes, (len(t), n_free) in factored form:
    D f(t) with D = K^-1 - R diag(-1/lam) L^T, applied once per load part (D is linear), not
    per sample: a constant shape, and a cos and a sin shape per harmonic. `rows`: only those
    free DOFs."""
    nf = len(system.free)
    take = slice(None) if rows is None else rows

    def modal_static(q: np.ndarray) -> np.ndarray:
        return basis.expand(-basis.reduce_vector(state_force(system, q)) / basis.lam)[nf:][take]

    P, Q = [], []
    if parts.constant is not None:
        P.append(np.ones_like(t))
        Q.append(parts.constant[take] - modal_static(forcing.constant))
    harm = [(q, w) for q, w in forcing.harmonics if np.any(q)]
    for (q, w), (xs, _) in zip(harm, parts.harmonics, strict=True):
        rh = xs[take] - (modal_static(q.real) + 1j * modal_static(q.imag))
        P += [np.cos(w * t), np.sin(w * t)]  # Re(e^{i w t} rh)
        Q += [rh.real, -rh.imag]
    n = nf if rows is None else len(rows)
    return LowRank(np.array(P).reshape(len(P), len(t)).T, np.array(Q).reshape(len(Q), n).T)


@dataclass(frozen=True)
class Controlled:
    e: LowRank  # (nt, n_free) displacements
    v: np.ndarray | Callable[[], np.ndarray] | None  # (nt, n_free) velocities (or how to compute them)
    basis: ModalBasis
    estimates: dict[str, float]  # per watched group
    widenings: int
    groups: tuple[str, ...]  # what the estimate watched
    eigenvalues: np.ndarray | None = None  # every eigenvalue computed (rigid-body ones removed)
    compared: ModalBasis | None = None  # the basis whose change to `basis` is the estimate

    @property
    def error_estimate(self) -> float:
        """The largest of the groups' estimates."""
        return max(self.estimates.values(), default=0.0)

    def notes(self, tol: float, correction: bool) -> dict:
        """The run's entries in a response's notes (and --json)."""
        return estimate_notes(self.estimates, tol) | {"static_correction": correction, "watched": list(self.groups)}

    @property
    def size(self) -> int:
        return self.basis.size


def estimate_notes(estimates: dict[str, float], tol: float) -> dict:
    """`error_estimate` per watched group, its largest, and the tolerance each must meet."""
    return {"error_estimate": dict(estimates), "max_error_estimate": max(estimates.values(), default=0.0), "tol": tol}


# The change between a basis and a wider one estimates the narrower one's error; the returned
# (wider) run's error is smaller by the convergence ratio rho of successive changes: rho / (1 - rho)
# x the change for a geometric convergence. With one change only, SAFETY x it; rho is capped at
# RHO_MAX. Measured on the Nelson-McVaugh step (the change against the true error of the wider
# run): lateral 0.00049 against 0.00051, slopes 0.0028 against 0.0045.
SAFETY = 2.0
RHO_MAX = 0.9


def bounding(
    change: dict[str, float], previous: dict[str, float] | None = None, narrower: bool = False
) -> dict[str, float]:
    """The estimate of the wider run's error per group from its `change` to the narrower run
    and, when known, the `previous` widening's change: max(SAFETY, rho / (1 - rho)) x the
    change, rho their ratio (capped at RHO_MAX). `narrower`: of the narrower run's error
    instead (the change plus the wider run's error, max(SAFETY, 1 / (1 - rho)) x it)."""
    out = {}
    for g, d in change.items():
        factor = SAFETY
        if previous and previous.get(g, 0.0) > 0:
            rho = min(d / previous[g], RHO_MAX)
            factor = max(SAFETY, (1.0 if narrower else rho) / (1.0 - rho))
        out[g] = factor * d
    return out


def wider(n: int) -> int:
    return n + max(MIN_COORDS, n // 2)


@dataclass(frozen=True)
class Reduction:
    """What an error-controlled reduction needs: the spectrum of the (mean) system, the
    projections that rank the modes, and the band that must be kept."""

    system: System
    spec: Spectrum
    Aq0: np.ndarray  # A q(0), state form
    fc: np.ndarray  # constant load, state form
    fh: list[tuple[np.ndarray, float]]  # harmonic loads, state form
    band: float
    groups: tuple[str, ...]  # what the error estimate watches
    about: np.ndarray | None = None  # (n_free,) the initial displacement the motion is measured about
    _content: list = field(default_factory=list, compare=False, repr=False)  # [(eig, its content)]

    @staticmethod
    def of(system: System, forcing: Forcing, spec: Spectrum, watch: tuple[str, ...] | None = None) -> Reduction:
        """`spec`: the spectrum of the system's state pencil (its eigenpairs, computed on
        demand, serve any forcing); `watch`: the groups the estimate controls (default: every
        group)."""
        return Reduction(
            system,
            spec,
            spec.A @ initial_state(system, forcing),
            state_force(system, forcing.constant),
            [(state_force(system, h), om) for h, om in forcing.harmonics if om != 0],
            BAND_FACTOR * forcing.max_frequency,
            check_watch(watch),
            None if forcing.initial_displacement is None else forcing.initial_displacement[system.free],
        )

    def content(self, eig: Eigen) -> np.ndarray:
        """Modal content of the response per mode: its displacement norm times the amplitude of
        its coordinate from the loads (computed once per spectrum: the start and every basis
        read it)."""
        if self._content and self._content[0][0] is eig:
            return self._content[0][1]
        p = self.spec.project
        amp = amplitudes(eig, p(self.Aq0), p(self.fc), [(p(f), w) for f, w in self.fh])
        content = column_norms(eig.R[len(self.system.free) :]) * amp
        self._content[:] = [(eig, content)]
        return content

    def basis(self, n: int) -> ModalBasis:
        """n complex coordinates: the modes inside the band, then by decreasing content, from a
        computed spectrum holding at least n modes the loads excite (modes of no content, as of
        the other plane or torsion under a lateral load, add nothing to a basis: a comparison
        basis made wider with them alone would change nothing and pass any tolerance)."""
        eig = self.spec.lowest(n)
        while not self.spec.complete and int(np.sum(self.significant(eig))) < n:
            eig = self.spec.lowest(2 * len(eig.lam))
        order = content_order(self.content(eig), eig.lam)
        inside = np.abs(eig.lam[order]) <= self.band
        order = np.concatenate([order[inside], order[~inside]])
        keep = selected(eig.lam, indices=list(order[: min(n, len(order))]))
        return ModalBasis(eig.lam[keep], eig.R[:, keep], self.spec.left(keep))

    def significant(self, eig: Eigen) -> np.ndarray:
        """The modes whose content is more than SIGNIFICANT of the largest."""
        c = self.content(eig)
        return c > SIGNIFICANT * max(float(c.max(initial=0.0)), 1e-300)

    def first_size(self, tol: float) -> int:
        """Coordinates holding every mode inside the band (at least MIN_COORDS); when the whole
        spectrum is known, also all but CONTENT_SLACK `tol` of the modal content (`content_size`), so that the
        widening starts near its end rather than at MIN_COORDS."""
        n = MIN_COORDS
        while True:
            eig = self.spec.lowest(n)
            inside = int(np.sum(np.abs(eig.lam) <= self.band))
            if self.spec.complete:
                return max(n, inside, content_size(self.content(eig), eig.lam, CONTENT_SLACK * tol))
            if inside < len(eig.lam):
                return max(n, inside)
            n = 2 * n

    def run(
        self,
        solve: Callable[[ModalBasis], tuple[np.ndarray, np.ndarray | None]],
        tol: float,
        n_coordinates: int | None = None,
        start: int | None = None,
    ) -> Controlled:
        """Widen the basis until the estimate meets `tol` (or use exactly `n_coordinates` coordinates,
        reporting the estimate); `solve(basis) -> (e, v)` histories on the free DOFs. `start`:
        the first basis size (default: every mode inside the band)."""
        tol = check_tol(tol)
        free = self.system.free
        if n_coordinates is not None:
            basis = self.basis(n_coordinates)
            e, v = solve(basis)
            wide = self.basis(wider(basis.size))
            e_wide, _ = solve(wide)
            est = group_changes(
                e, e_wide, free, self.groups, self.about, group_lengths(self.system)
            )  # the narrower run's error, returned
            return Controlled(e, v, basis, est, 0, self.groups, compared=wide)
        basis = self.basis(start or self.first_size(tol))
        e, v = solve(basis)
        est: dict[str, float] = {}
        previous = None
        for widenings in range(64):
            stage(f"reduced basis: {basis.size} coordinates against {wider(basis.size)}")
            wide = self.basis(wider(basis.size))
            e_wide, v_wide = solve(wide)
            change = group_changes(e, e_wide, free, self.groups, self.about, group_lengths(self.system))
            est = bounding(change, previous)
            if max(est.values(), default=0.0) <= tol or wide.size == basis.size:
                return Controlled(e_wide, v_wide, wide, est, widenings, self.groups, compared=basis)
            basis, e, v, previous = wide, e_wide, v_wide, change
        raise unmet(tol, max(est.values(), default=float("nan")), basis.size, "widening it further does not meet it")


def unmet(tol: float, est: float, size: int, why: str) -> InputError:
    """The one-line error of a reduction that cannot reach `tol`: what it reached and why not."""
    reached = f"reaches only {est:.2g}" if np.isfinite(est) else "is not checked"
    return InputError(
        "tol",
        f"{tol:g}",
        f"the reduced basis {reached} with {size} coordinates, and {why}; use --method full or a larger --tol",
    )


ESTIMATE_SAMPLES = 512  # sample times the widening compares on (the returned run uses all)


def estimate_times(n: int, count: int = ESTIMATE_SAMPLES) -> np.ndarray:
    """Indices of `count` of n samples, one drawn at random (fixed seed) in each of `count` equal
    strata: the stratified sample's mean square is an unbiased estimate of the whole history's,
    and unlike every k-th sample it cannot alias onto one frequency."""
    if n <= 2 * count:
        return np.arange(n)
    edges = np.linspace(0, n, count + 1)
    u = np.random.default_rng(0).random(count)
    return np.unique(np.minimum((edges[:-1] + u * np.diff(edges)).astype(int), n - 1))


# samples x states up to which a model whose whole spectrum comes at once compares its bases on
# every sample time: its widening starts from the modal content and usually ends at the first
# comparison, which the sample would then repeat on every time (Nelson-McVaugh, 5001 samples x
# 190 states: 1.5-2 ms of a 30 ms reduced step)
WHOLE_HISTORY = 2_000_000


def compared_times(t: np.ndarray, n_states: int) -> np.ndarray:
    """The sample times the widening compares bases on: every one for a small dense model and a
    short history (`WHOLE_HISTORY`), else the stratified sample (`estimate_times`)."""
    if n_states <= REDUCTION_DENSE and len(t) * n_states <= WHOLE_HISTORY:
        return t
    return t[estimate_times(len(t))]


def reduced_response(
    system: System,
    forcing: Forcing,
    t: np.ndarray,
    speed: float,
    tol: float = DEFAULT_TOL,
    n_coordinates: int | None = None,
    correction: bool = True,
    watch: tuple[str, ...] | None = None,
    spectrum: Spectrum | None = None,
) -> Controlled:
    """Complex modal response of the time-invariant system on the fewest coordinates whose
    a-posteriori error estimate is at most `tol` (or exactly `n_coordinates` coordinates, with the
    estimate reported); InputError naming the tolerance reached when no basis meets it.
    The bases are compared on a stratified sample of the times (`estimate_times`); the
    returned run and its estimate are evaluated at every sample time. `spectrum`: the
    system's at `speed` (`Spectrum.of`), kept from an earlier run, whose eigenpairs this run
    reuses and extends."""
    spec = Spectrum.of(system, speed) if spectrum is None else spectrum
    with spec.lock:
        return _reduced_response(system, forcing, t, tol, n_coordinates, correction, watch, spec)


def _reduced_response(system, forcing, t, tol, n_coordinates, correction, watch, spec: Spectrum) -> Controlled:
    nf = len(system.free)
    red = Reduction.of(system, forcing, spec, watch=watch)
    parts = StaticParts.of(lambda q: solve_static(system, q)[system.free], forcing) if correction else None

    def displacements(basis: ModalBasis, ts: np.ndarray, rows: np.ndarray | None = None) -> LowRank:
        """(len(ts), n_free) displacements in factored form, or only the free DOFs `rows`."""
        e = modal_factors(
            basis, red.fc, red.fh, basis.reduce_vector(red.Aq0), ts, nf + (rows if rows is not None else np.arange(nf))
        )
        return e if parts is None else e.plus(static_correction(system, basis, parts, forcing, ts, rows))

    def on(ts: np.ndarray) -> Callable[[ModalBasis], tuple[LowRank, None]]:
        return lambda basis: (displacements(basis, ts), None)

    ts = compared_times(t, red.spec.n_states)
    out = red.run(on(ts), tol, n_coordinates)
    if len(ts) < len(t):  # the returned run and its estimate at every sample time (on the watched DOFs)
        e = displacements(out.basis, t)
        watched = np.flatnonzero(watched_columns(system.free, red.groups))
        other = displacements(out.compared, t, watched)
        mine = e.columns(watched)
        narrow, wide = (other, mine) if out.compared.size < out.basis.size else (mine, other)
        about = None if red.about is None else red.about[watched]
        change = group_changes(narrow, wide, system.free[watched], red.groups, about, group_lengths(system))
        out = replace(out, e=e, estimates=change if n_coordinates is not None else bounding(change))
        if n_coordinates is None and out.error_estimate > tol:  # a transient the sample missed: widen on every time
            out = red.run(on(t), tol, None, start=out.compared.size)
    basis = out.basis
    v = lambda: modal_factors(basis, red.fc, red.fh, basis.reduce_vector(red.Aq0), t, slice(0, nf)).dense()  # noqa: E731
    return replace(out, v=v, eigenvalues=red.spec.eig.lam)
