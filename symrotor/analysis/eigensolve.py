"""Eigenpairs of the state pencil (lambda A + B) r = 0 with left vectors l^T (lambda A + B) = 0.

Two solvers, chosen by measured cost (`benchmarks/suite.py`, "eigensolver crossover"):

- `dense`: every eigenvalue, LAPACK on S = -A^-1 B (one Cholesky solve with M); cubic in the
  state size (73 ms at 358 states, 1.0 s at 1008, one BLAS thread).
- `ShiftInvert`: the k eigenvalues nearest a shift sigma by implicitly restarted Arnoldi
  (ARPACK) on (B + sigma A)^-1 A. The shifted pencil is factorized once (SuperLU); the same
  factors solve the adjoint (`trans="T"`), so the left vectors cost a second Arnoldi run and
  no second factorization, and asking for more modes reuses the factors too
  (14 ms for 36 pairs with left vectors at 358 states, 26 ms at 1008).

Every returned pair passes a residual check, ||(lambda A + B) r|| <= RESIDUAL_TOL
(|lambda| ||A|| + ||B||) ||r|| and the same for l; a failing pair is never returned.
"""

from __future__ import annotations

import functools

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sps
import scipy.sparse.linalg as spla
from scipy.optimize import linear_sum_assignment
from scipy.sparse.csgraph import connected_components

from symrotor.analysis.complex_blocks import column_norms, real_times, sparse_times
from symrotor.analysis.state import pencil
from symrotor.errors import EigenError
from symrotor.progress import stage

RESIDUAL_TOL = 1e-8
# ARPACK's relative accuracy of the Ritz values: 1e-13 restarted for 26 s (46 pairs of a
# 1000-element shaft at rest, every eigenvalue double) where 1e-10 takes 3 s; every pair still
# faces the residual check
ARNOLDI_TOL = 1e-10
FIRST_RESTARTS = 12  # then the pairs are checked themselves (a well-separated spectrum converges in 2-3)
DENSE_STATES = 160  # measured crossover: dense LAPACK is cheaper below this many states
DENSE_FRACTION = 0.25  # ... and whenever more than this fraction of the spectrum is wanted
DENSE_MAX = 6000  # largest state space the dense fallback may take (memory ~ 16 n^2 bytes x 4)


def no_left(R: np.ndarray) -> np.ndarray:
    """The left vectors of a solve that did not compute them: zeros shaped like R, as a
    read-only view that takes no memory (R is 2n x k complex: 3.8 GB at 10^6 elements)."""
    return np.broadcast_to(np.zeros((), dtype=R.dtype), R.shape)


def state_operator(A, B) -> np.ndarray:
    """S = -A^-1 B = [[-M^-1 Cs, -M^-1 K], [I, 0]] from the blocks of A = [[0, M], [M, Cs]],
    B = [[-M, 0], [0, K]]: one Cholesky solve with M instead of a solve with A."""
    return _state_operator(*dense_blocks(A, B))[0]


def dense_blocks(A, B) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dense (M, Cs, K) of the state form."""
    n = A.shape[0] // 2
    Ad, Bd = _dense_array(A), _dense_array(B)
    return Ad[:n, n:], Ad[n:, n:], Bd[n:, n:]


def _state_operator(M: np.ndarray, Cs: np.ndarray, K: np.ndarray):
    """(S, solve with M): `state_operator` of the dense blocks and what solving with A^T needs."""
    n = len(M)
    solve_m = _m_solver(M)
    X = solve_m(np.hstack([Cs, K]))
    S = np.zeros((2 * n, 2 * n))
    S[:n] = -X
    S[n:, :n] = np.eye(n)
    return S, solve_m


def _m_solver(M: np.ndarray):
    """Y -> M^-1 Y by Cholesky (a general solve when M is not positive definite); a complex Y
    as its real and imaginary parts side by side (a real factor with a complex right-hand side
    is solved in complex arithmetic, twice the work)."""
    try:
        factor = sla.cho_factor(M, check_finite=False)
        real_solve = lambda Y: sla.cho_solve(factor, Y, check_finite=False)  # noqa: E731
    except np.linalg.LinAlgError:
        real_solve = lambda Y: np.linalg.solve(M, Y)  # noqa: E731

    def solve_m(Y: np.ndarray) -> np.ndarray:
        if not np.iscomplexobj(Y):
            return real_solve(Y)
        if Y.ndim == 1:
            X = real_solve(np.column_stack([Y.real, Y.imag]))
            return X[:, 0] + 1j * X[:, 1]
        X = real_solve(np.hstack([Y.real, Y.imag]))
        return X[:, : Y.shape[1]] + 1j * X[:, Y.shape[1] :]

    return solve_m


def _dense_array(X) -> np.ndarray:
    return X.toarray() if sps.issparse(X) else np.asarray(X)


def decoupled(M: np.ndarray, Cs: np.ndarray, K: np.ndarray) -> list[np.ndarray]:
    """The DOFs of each independent part of M e'' + Cs e' + K e = 0 (the connected sets of the
    coupling graph; an uncracked rotor's torsion is one part, its bending another), largest first."""
    coupled = (M != 0) | (Cs != 0) | (K != 0)
    if coupled.all():  # a projected (Ritz) pencil: one part, no graph to search
        return [np.arange(len(M))]
    count, label = connected_components(sps.csr_matrix(coupled), directed=False)
    parts = [np.flatnonzero(label == c) for c in range(count)]
    return sorted(parts, key=len, reverse=True)


class Adjoint:
    """Solves with A = [[0, M], [M, Cs]] and its transpose, by two Cholesky solves with M: what
    turns the left vectors y of S = -A^-1 B into the pencil's, l = A^-T conj(y), and projects a
    force on them without forming l, l^T f = conj(y)^T (A^-1 f)."""

    def __init__(self, M: np.ndarray, Cs: np.ndarray):
        self.n, self._M, self._Cs = len(M), M, Cs

    # made on first use: a caller without left vectors (a Campbell diagram, speed by speed)
    # never solves with A
    @functools.cached_property
    def solve_m(self):
        return _m_solver(self._M)

    @functools.cached_property
    def Cs(self) -> sps.csr_matrix:
        """Cs sparse for its products (a dense real Cs times complex vectors was made complex
        first: 0.4 ms of the Nelson-McVaugh rotor's 0.8 ms of left vectors)."""
        return sps.csr_matrix(self._Cs)

    @functools.cached_property
    def CsT(self) -> sps.csr_matrix:
        return self.Cs.T.tocsr()

    def left(self, Yc: np.ndarray) -> np.ndarray:
        """A^-T Yc (Yc: conjugated left vectors of S): A^T l = y by blocks, A^T = [[0, M], [M, Cs^T]]:
        M l2 = y1, M l1 = y2 - Cs^T l2."""
        n = self.n
        l2 = self.solve_m(Yc[:n])
        return np.concatenate([self.solve_m(Yc[n:] - _times(self.CsT, l2)), l2])

    def solve(self, f: np.ndarray) -> np.ndarray:
        """A^-1 f: M x2 = f1, M x1 = f2 - Cs x2."""
        n = self.n
        x2 = self.solve_m(f[:n])
        return np.concatenate([self.solve_m(f[n:] - _times(self.Cs, x2)), x2])


def _times(S: sps.csr_matrix, x: np.ndarray) -> np.ndarray:
    """S x for a vector or a block of columns (a complex block by its real view)."""
    return S @ x if x.ndim == 1 else sparse_times(S, x)


def dense(A, B, left: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All eigenpairs: standard eigenproblem of S = -A^-1 B (QZ on the badly scaled pencil
    (-B, A) returned spurious unstable eigenvalues for stepped rotors). Right vectors of S are
    the pencil's; a left vector y of S gives the pencil's l = A^-T conj(y). L = 0 without `left`."""
    lam, R, Yc, adjoint = dense_adjoint(A, B, left)
    return lam, R, (adjoint.left(Yc) if left else no_left(R))


def dense_adjoint(A, B, left: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray, Adjoint]:
    """(lam, R, conj(Y), adjoint): `dense` with S's conjugated left vectors, which `adjoint`
    turns into the pencil's (for the columns wanted only). Independent parts of the system
    (`decoupled`) are solved one at a time: LAPACK's cost is cubic, so the Nelson-McVaugh
    rotor's bending (152 states) and torsion (38) cost 0.6 of its 190 states together (7.0
    against 11.4 ms); their vectors are zero outside their own states."""
    M, Cs, K = dense_blocks(A, B)
    parts = decoupled(M, Cs, K)
    n = len(M)
    stage(f"dense eigensolve ({2 * n} states)")
    if len(parts) == 1:
        lam, R, Yc = _dense_part(M, Cs, K, left)
        return lam, R, Yc, Adjoint(M, Cs)
    lam, R = [], np.zeros((2 * n, 2 * n), complex)
    Yc = np.zeros((2 * n, 2 * n), complex) if left else None
    col = 0
    for dofs in parts:
        ix = np.ix_(dofs, dofs)
        lp, Rp, Yp = _dense_part(M[ix], Cs[ix], K[ix], left)
        states = np.concatenate([dofs, n + dofs])
        cols = slice(col, col + len(lp))
        R[states, cols] = Rp
        if left:
            Yc[states, cols] = Yp
        lam.append(lp)
        col += len(lp)
    return np.concatenate(lam), R, (Yc if left else no_left(R)), Adjoint(M, Cs)


def _dense_part(M: np.ndarray, Cs: np.ndarray, K: np.ndarray, left: bool) -> tuple:
    """(lam, R, conj(Y)) of S for one coupled system, from its dense blocks."""
    S, _ = _state_operator(M, Cs, K)
    if not left:
        lam, R = sla.eig(S, right=True, overwrite_a=True, check_finite=False)
        return lam, R, no_left(R)
    lam, vl, vr = sla.eig(S, left=True, right=True, overwrite_a=True, check_finite=False)
    return lam, vr, vl.conj()


def state_blocks(A, B) -> tuple | None:
    """(M, Cs, K) when (A, B) has the state form A = [[0, M], [M, Cs]], B = [[-M, 0], [0, K]],
    else None."""
    n = A.shape[0] // 2
    A, B = sps.csr_matrix(A), sps.csr_matrix(B)
    if 2 * n != A.shape[0] or A[:n, :n].nnz or B[:n, n:].nnz or B[n:, :n].nnz:
        return None
    M = A[:n, n:]
    if abs(A[n:, :n] - M).max() != 0 or abs(B[:n, :n] + M).max() != 0:
        return None
    return M.tocsc(), A[n:, n:].tocsc(), B[n:, n:].tocsc()


def given_blocks(A, B, blocks: tuple | None) -> tuple | None:
    """(M, Cs, K) as CSC: the caller's `blocks`, else those found in (A, B) (`state_blocks`)."""
    return state_blocks(A, B) if blocks is None else tuple(sps.csc_matrix(X) for X in blocks)


class ShiftInvert:
    """The pencil factorized at one shift `sigma` (real: a real factorization), for any number
    of eigenpairs nearest to it, right and left.

    For the state form the 2n x 2n shifted pencil is never factorized: eliminating the first
    block row, (B + sigma A) x = A v becomes Q x2 = M v1 + (Cs + sigma M) v2 with the n x n
    quadratic pencil Q = sigma^2 M + sigma Cs + K (banded for a shaft), and x1 = sigma x2 - v2
    (M is positive definite). The adjoint is the same with Cs^T, K^T and Q^T. Measured on a
    10 000-element shaft: the 2n factorization made 20 pairs with left vectors take 9.6 s."""

    def __init__(self, A, B, sigma: complex = 0.0, blocks: tuple | None = None, check: ResidualCheck | None = None):
        """`blocks`: (M, Cs, K) of the state form when the caller has them (else found in A, B);
        `check`: the caller's residual check of (A, B), when it has one (else made on first use)."""
        self.A, self.B = A, B
        self._check = check
        self.sigma = sigma
        self.n = A.shape[0]
        self.dtype = np.result_type(float, type(sigma))
        self.blocks = given_blocks(A, B, blocks)
        self._rhs: dict[bool, sps.csr_matrix] = {}
        stage(f"factorizing the pencil at the shift ({self.n} states)")
        if self.blocks is not None:
            M, Cs, K = self.blocks
            self.lu = spla.splu((sigma * sigma * M + sigma * Cs + K).tocsc())
        else:
            self.lu = spla.splu((sps.csc_matrix(B) + sigma * sps.csc_matrix(A)).tocsc())

    @property
    def check(self) -> ResidualCheck:
        """The residual check of (A, B), prepared once for every check of this factorization."""
        if self._check is None:
            self._check = ResidualCheck(self.A, self.B)
        return self._check

    def rhs(self, adjoint: bool) -> sps.csr_matrix:
        """[M, Cs + sigma M] (Cs^T for the adjoint; M = M^T): the right-hand side M v1 + (Cs +
        sigma M) v2 as one product; built on first use (a solve without left vectors never
        needs the adjoint's)."""
        if adjoint not in self._rhs:
            M, Cs, _ = self.blocks
            C = Cs.T.tocsc() if adjoint else Cs
            self._rhs[adjoint] = sps.hstack([M, (C + self.sigma * M)]).tocsr()
        return self._rhs[adjoint]

    def _op(self, adjoint: bool) -> spla.LinearOperator:
        # (lambda A + B) r = 0  <=>  -(B + sigma A)^-1 A r = r / (lambda - sigma)
        if self.blocks is not None:
            W = self.rhs(adjoint)
            h, sg, trans = self.n // 2, self.sigma, "T" if adjoint else "N"

            def mv(v):
                x2 = self.lu.solve(W @ v, trans=trans)
                return np.concatenate([v[h:] - sg * x2, -x2])
        elif adjoint:
            AT = sps.csr_matrix(self.A.T)
            mv = lambda x: -self.lu.solve(AT @ x, trans="T")  # noqa: E731
        else:
            A = sps.csr_matrix(self.A)
            mv = lambda x: -self.lu.solve(A @ x)  # noqa: E731
        return spla.LinearOperator((self.n, self.n), matvec=mv, dtype=self.dtype)

    def _arnoldi(self, k: int, adjoint: bool) -> tuple[np.ndarray, np.ndarray]:
        v0 = np.ones(self.n, dtype=self.dtype)  # deterministic start (ARPACK's random one varies run to run)
        # 2k + 1 Arnoldi vectors (ARPACK's work per restart grows as n ncv^2); when that stalls
        # (a rigid-body, defective zero eigenvalue next to the shift restarted for 100-190 ms on
        # the NM rotor with 26 or 40 pairs), once more with 3k + 1 (6-13 ms there)
        op = self._op(adjoint)
        ncv = min(self.n - 1, max(2 * k + 1, k + 20))
        try:
            mu, V = spla.eigs(op, k=k, which="LM", tol=ARNOLDI_TOL, v0=v0, ncv=ncv, maxiter=FIRST_RESTARTS)
        except spla.ArpackNoConvergence as exc:
            # Exactly repeated eigenvalues (an isotropic rotor at rest: every one double) end
            # ARPACK without success with every wanted pair there; when they all pass the
            # residual check, they are used instead of running again wider (measured: 1.3 s
            # saved of 2.7 for 24 pairs of a 3000-element shaft)
            if len(exc.eigenvalues) == k:
                lam, V = self.sigma + 1.0 / exc.eigenvalues, np.ascontiguousarray(exc.eigenvectors)
                if (self.check.residuals(lam, V, adjoint) <= RESIDUAL_TOL).all():
                    return lam, V
            mu, V = self._arnoldi_wide(op, k, v0)
        return self.sigma + 1.0 / mu, np.ascontiguousarray(V)  # ARPACK's are Fortran-ordered: 2x slower products

    def _arnoldi_wide(self, op, k: int, v0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ncv = min(self.n - 1, max(3 * k + 1, k + 20))
        try:
            return spla.eigs(op, k=k, which="LM", tol=ARNOLDI_TOL, v0=v0, ncv=ncv, maxiter=max(300, 10 * k))
        except spla.ArpackNoConvergence as exc:
            # With exactly repeated, purely imaginary eigenvalues (an undamped isotropic rotor at
            # rest) ARPACK can report every wanted pair converged and still end without success;
            # those pairs are used, as every pair faces the residual check anyway.
            if len(exc.eigenvalues) < k:
                raise EigenError(f"Arnoldi did not converge for {k} eigenpairs near {self.sigma}") from exc
            return exc.eigenvalues, exc.eigenvectors

    def eigs(self, k: int, left: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The k eigenpairs nearest sigma: (lam, R, L); L = 0 without `left`. Left and right
        runs are paired by an optimal assignment on the eigenvalues, so a repeated eigenvalue
        gets as many distinct left vectors as right ones."""
        stage(f"Arnoldi, {k} eigenpairs")
        lam, R = self._arnoldi(k, adjoint=False)
        if not left:
            return lam, R, no_left(R)
        stage(f"Arnoldi, {k} eigenpairs of the adjoint (left vectors)")
        lamt, L = self._arnoldi(k, adjoint=True)
        rows, cols = linear_sum_assignment(np.abs(lam[:, None] - lamt[None, :]))
        order = np.empty(k, dtype=int)
        order[rows] = cols
        return lam, R, L[:, order]


class ResidualCheck:
    """A pencil prepared for residual checks: CSR (A, B), their transposes (made on the first
    adjoint check) and 1-norms, once for every check of the same pencil."""

    def __init__(self, A, B):
        self._pencil = {False: self._with_norms(sps.csr_matrix(A), sps.csr_matrix(B))}

    @staticmethod
    def _with_norms(A, B) -> tuple:
        return A, B, spla.norm(A, 1), spla.norm(B, 1)

    def residuals(self, lam: np.ndarray, X: np.ndarray, adjoint: bool = False) -> np.ndarray:
        """Relative residuals ||(lam A + B) x|| / ((|lam| ||A|| + ||B||) ||x||) per column
        (transposed pencil with `adjoint`)."""
        if adjoint not in self._pencil:  # row-major again: a CSC product with C-ordered vectors is 2-3x slower
            A, B, _, _ = self._pencil[False]
            self._pencil[True] = self._with_norms(A.T.tocsr(), B.T.tocsr())
        A, B, nA, nB = self._pencil[adjoint]
        out = np.empty(len(lam))
        step = block_columns(X.shape[0])
        for j in range(0, len(lam), step):  # a few columns at a time: no 2n x k temporaries
            c = slice(j, j + step)
            x = X[:, c]
            res = sparse_times(A, x)
            res *= lam[None, c]
            res += sparse_times(B, x)
            scale = (np.abs(lam[c]) * nA + nB) * np.maximum(column_norms(x), 1e-300)
            out[c] = column_norms(res) / scale
        return out

    def passed(self, lam: np.ndarray, R: np.ndarray, L: np.ndarray, left: bool) -> np.ndarray:
        """Boolean mask of the pairs that pass RESIDUAL_TOL (right, and left with `left`)."""
        ok = self.residuals(lam, R) <= RESIDUAL_TOL
        if left:
            ok &= self.residuals(lam, L, adjoint=True) <= RESIDUAL_TOL
        return ok


class StateBlocks(ResidualCheck):
    """The state pencil A = [[0, M], [M, Cs]], B = [[-M, 0], [0, K]] kept as its n x n blocks:
    products with A and the residual checks of `ResidualCheck` (the same residuals and norms)
    without the 2n x 2n matrices (a large model's modal analysis held 3.2 kB per element in
    them)."""

    def __init__(self, M, Cs, K):
        self.M, self.Cs, self.K = (sps.csr_matrix(X) for X in (M, Cs, K))
        self._transposed: tuple | None = None
        self.shape = (2 * M.shape[0], 2 * M.shape[0])
        col = lambda X: np.asarray(abs(X).sum(axis=0)).ravel()  # noqa: E731
        row = lambda X: np.asarray(abs(X).sum(axis=1)).ravel()  # noqa: E731
        # ||A||_1 and ||B||_1 by columns; the adjoint's (A^T, B^T) by rows
        self.norms = {
            False: (float((col(self.M) + col(self.Cs)).max()), float(max(col(self.M).max(), col(self.K).max()))),
            True: (float((row(self.M) + row(self.Cs)).max()), float(max(row(self.M).max(), row(self.K).max()))),
        }

    def __matmul__(self, X: np.ndarray) -> np.ndarray:
        """A X = [M X2; M X1 + Cs X2]."""
        n = self.M.shape[0]
        X1, X2 = X[:n], X[n:]
        return np.concatenate([self.M @ X2, self.M @ X1 + self.Cs @ X2])

    def _blocks(self, adjoint: bool) -> tuple:
        if not adjoint:
            return self.M, self.Cs, self.K
        if self._transposed is None:
            self._transposed = (self.M, self.Cs.T.tocsr(), self.K.T.tocsr())  # M = M^T
        return self._transposed

    def residuals(self, lam: np.ndarray, X: np.ndarray, adjoint: bool = False) -> np.ndarray:
        """`ResidualCheck.residuals`: (lam A + B) x = [M (lam x2 - x1); lam (M x1 + Cs x2) + K x2],
        Cs^T and K^T for the adjoint."""
        M, Cs, K = self._blocks(adjoint)
        nA, nB = self.norms[adjoint]
        n = M.shape[0]
        out = np.empty(len(lam))
        step = block_columns(X.shape[0])
        for j in range(0, len(lam), step):
            c = slice(j, j + step)
            x1, x2, lj = X[:n, c], X[n:, c], lam[None, c]
            top = sparse_times(M, x2 * lj - x1)
            low = sparse_times(M, x1) + sparse_times(Cs, x2)
            low *= lj
            low += sparse_times(K, x2)
            scale = (np.abs(lam[c]) * nA + nB) * np.maximum(column_norms(X[:, c]), 1e-300)
            out[c] = np.sqrt(column_norms(top) ** 2 + column_norms(low) ** 2) / scale
        return out


def residuals(A, B, lam: np.ndarray, X: np.ndarray, adjoint: bool = False) -> np.ndarray:
    """`ResidualCheck.residuals` of one pencil, once."""
    return ResidualCheck(A, B).residuals(lam, X, adjoint)


# entries of one temporary in a block of columns (a residual product, a refinement direction):
# 32 MB of complex, the size glibc's allocator still reuses instead of mapping fresh pages each
# time; a small model takes every column at once. At 10^5 elements 16 columns of 2n rows were
# 256 MB per temporary and put 0.7 GB on the modal analysis' peak.
BLOCK_ENTRIES = 2**21


def block_columns(rows: int) -> int:
    """Columns per block of `rows`-long vectors (at least one); read the other way, rows per
    block of an array with `rows` columns."""
    return max(1, BLOCK_ENTRIES // max(rows, 1))


def checked(A, B, lam: np.ndarray, R: np.ndarray, L: np.ndarray, left: bool) -> np.ndarray:
    """`ResidualCheck.passed` of one pencil, once."""
    return ResidualCheck(A, B).passed(lam, R, L, left)


def orthonormal(X: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the columns of X by their Gram matrix (two n x m products: an
    SVD of the tall matrix cost 0.7 s at 10^5 rows); directions below 1e-6 of the largest
    singular value dropped, zero columns first. X is overwritten: the basis is formed in its
    memory a block of rows at a time (a large model's peak had held three n x m copies)."""
    norm = column_norms(X)
    if not (norm > 0).all():
        X = X[:, norm > 0]  # a copy without the zero columns
        norm = norm[norm > 0]
    X /= norm
    for first in (True, False):  # twice (CholQR2): orthonormal to round-off
        w, U = np.linalg.eigh(X.T @ X)
        keep = w > 1e-12 * w.max() if first else np.ones(len(w), bool)
        X = rows_times(X, U[:, keep] / np.sqrt(w[keep]))
    return X


def rows_times(X: np.ndarray, W: np.ndarray) -> np.ndarray:
    """X W in X's memory (W: m x m' with m' <= m), a block of rows at a time; the first m'
    columns of X are returned."""
    m = W.shape[1]
    step = block_columns(X.shape[1])
    for r in range(0, X.shape[0], step):
        X[r : r + step, :m] = X[r : r + step] @ W
    return X[:, :m]


def undamped_modes(Ks, M, m: int, lu) -> np.ndarray:
    """The lowest m eigenvectors of the symmetric (K_s, M): dense up to 600 DOFs, else
    shift-invert Lanczos with `lu`, the factorization of K_s + RITZ_SHIFT M."""
    n = M.shape[0]
    m = min(m, n)
    if n <= 600 or m >= n // 3:
        return sla.eigh(Ks.toarray(), M.toarray(), subset_by_index=[0, m - 1])[1]
    inv = spla.LinearOperator((n, n), matvec=lu.solve, dtype=float)
    return spla.eigsh(Ks, k=m, M=M, sigma=-RITZ_SHIFT, which="LM", OPinv=inv, v0=np.ones(n), tol=ARNOLDI_TOL)[1]


BAND_MAX = 64  # half-bandwidth up to which a symmetric positive definite matrix is factorized banded


class BandedCholesky:
    """Cholesky factor of a symmetric positive definite matrix of small half-bandwidth (a
    shaft's node-major DOFs: two nodes' worth, 9), stored by diagonals (LAPACK pbtrf): n (u + 1)
    numbers, against SuperLU's general LU with its fill and indices (measured at 10^5
    elements: 40 MB against SuperLU's 0.3 GB)."""

    def __init__(self, S, u: int):
        coo = sps.triu(S, format="coo")
        ab = np.zeros((u + 1, S.shape[0]))
        ab[u + coo.row - coo.col, coo.col] = coo.data
        self.factor = sla.cholesky_banded(ab, lower=False, check_finite=False)

    def solve(self, b: np.ndarray) -> np.ndarray:
        return sla.cho_solve_banded((self.factor, False), b, check_finite=False)


def symmetric_factor(S):
    """A factorization of the symmetric S with `.solve`: banded Cholesky when S is positive
    definite with a half-bandwidth of at most BAND_MAX, else SuperLU."""
    coo = S.tocoo()
    u = int(np.abs(coo.row - coo.col).max(initial=0))
    if u <= BAND_MAX:
        try:
            return BandedCholesky(S, u)
        except np.linalg.LinAlgError:  # not positive definite
            pass
    return spla.splu(sps.csc_matrix(S))


# K_s + s M with s = 1 rad^2/s^2 (the state solver's shift squared): K_s may be singular (a free
# rigid-body motion); a shift relative to the stiffness-to-mass diagonal ratio (1e-6 of it, the
# first choice) exceeded the lowest eigenvalues on a fine mesh
RITZ_SHIFT = 1.0
RITZ_STATES = 20_000  # state sizes from which the lowest pairs are tried on a symmetric Ritz basis first


def ritz_lowest(
    A, B, k: int, left: bool, blocks: tuple | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The k eigenpairs of smallest |lambda| from a Ritz basis, or None when a pair fails the
    residual check (the caller then runs Arnoldi). The basis: the lowest undamped modes of
    (K_s, M) by shift-invert Lanczos on the n x n symmetric pencil (half the state, real,
    symmetric: far cheaper than Arnoldi on the 2n state pencil), enriched with their static
    responses (K_s + s M)^-1 Cs V to the damping and gyroscopic forces (`analysis.ritz`
    explains the choice); M, Cs, K projected and the small pencil solved densely, right and
    left. The pairs whose residual exceeds REFINE_TOL add their residuals' static responses
    and the pencil is solved again (none: nothing added, as at rest and undamped, where the
    undamped modes are the modes, or a converged basis). Every returned pair passes the same
    residual check as Arnoldi's, computed on the blocks (`StateBlocks`: A and B may be None
    when `blocks` are given)."""
    if blocks is None:
        blocks = state_blocks(A, B) if A is not None else None
    if blocks is None:
        return None
    check = StateBlocks(*blocks)
    M, Cs, K = check.M, check.Cs, check.K
    n = M.shape[0]
    m = min(n - 2, k // 2 + 8)
    Ks = symmetric_part(K)
    stage(f"factorizing K_s + M ({n} DOFs)")
    lu = symmetric_factor(Ks + RITZ_SHIFT * M)
    stage(f"{m} undamped modes (Lanczos)")
    try:
        V = undamped_modes(Ks, M, m, lu)
    except spla.ArpackNoConvergence:
        return None
    Q = orthonormal(np.hstack([V, lu.solve(np.asarray(Cs @ V))]))
    del V

    def solve_projected(Q: np.ndarray):
        lam, Yr, Yl = dense(*pencil(*(Q.T @ np.asarray(Y @ Q) for Y in (M, Cs, K))), left)
        keep = np.argsort(np.abs(lam), kind="stable")[:k]
        return lam[keep], Yr[:, keep], Yl[:, keep]

    stage(f"Ritz pencil on {Q.shape[1]} vectors")
    lam, Yr, Yl = solve_projected(Q)
    stage("refining the Ritz pairs")
    directions = refinement(check, lu, lam, Q, Yr[Q.shape[1] :])
    if directions is not None:
        C = Q.T @ directions
        step = block_columns(directions.shape[1])
        for r in range(0, n, step):  # minus their part in Q, in place
            directions[r : r + step] -= Q[r : r + step] @ C
        Q = np.hstack([Q, orthonormal(directions)])
        del directions
        lam, Yr, Yl = solve_projected(Q)
    del lu  # not needed for the vectors: its memory is free for them (10^6 elements: 0.4 GB)
    order = np.lexsort((-lam.imag, np.abs(lam.imag)))  # `finish`'s order: it then gathers nothing
    lam, Yr, Yl = lam[order], Yr[:, order], Yl[:, order]
    # The state vectors' displacement halves Q Y2 first; then, Q freed, the velocity halves as
    # lambda times them (a state-form eigenvector, right or left, is [lambda x; x]: the first
    # block row of (lambda A + B) r = 0 is M (lambda x - v) = 0). The pages of the first halves
    # are written only then, so Q and the vectors are never resident together: at 10^6 elements
    # that is 1.8 GB of the peak.
    q = Q.shape[1]
    stage(f"{len(lam)} eigenvectors")
    vectors = [np.empty((2 * n, len(lam)), dtype=complex) for _ in range(2 if left else 1)]
    for V, Y in zip(vectors, (Yr, Yl), strict=False):
        real_times(Q, Y[q:], out=V[n:])
    del Q
    for V in vectors:
        np.multiply(V[n:], lam[None, :], out=V[:n])
    R = vectors[0]
    L = vectors[1] if left else no_left(R)
    stage("residual check")
    return (lam, R, L) if check.passed(lam, R, L, left).all() else None


# the residual of a Ritz pair relative to its own terms, ||(lam^2 M + lam Cs + K) x|| /
# (||lam^2 M x|| + ||lam Cs x|| + ||K x||), above which it refines the basis (the normwise
# backward error is too forgiving for the lowest modes: 5.5e-14 of it left a 10^4-element
# shaft's first eigenvalue 2.4e-7 off)
REFINE_TOL = 1e-11


def refinement(check: StateBlocks, lu, lam: np.ndarray, Q: np.ndarray, Yd: np.ndarray) -> np.ndarray | None:
    """The static responses (K_s + s M)^-1 of the residuals (lam^2 M + lam Cs + K) x of the Ritz
    displacements x = Q Yd whose residual relative to its terms exceeds REFINE_TOL, real and
    imaginary parts; None when every pair meets it. One of each conjugate pair (the other's
    residual is its conjugate: the same two directions); x is formed a block of columns at a
    time."""
    reps = np.flatnonzero(lam.imag >= 0)
    out, used = None, 0
    step = block_columns(Q.shape[0])
    for j in range(0, len(reps), step):
        c = reps[j : j + step]
        xj, lj = real_times(Q, Yd[:, c]), lam[c]
        terms = (sparse_times(check.M, xj) * lj**2, sparse_times(check.Cs, xj) * lj, sparse_times(check.K, xj))
        res = terms[0] + terms[1] + terms[2]
        miss = column_norms(res) / np.maximum(sum(column_norms(t) for t in terms), 1e-300) > REFINE_TOL
        if miss.any():
            if out is None:
                out = np.empty((Q.shape[0], 2 * len(reps)))
            k = int(miss.sum())
            out[:, used : used + 2 * k] = lu.solve(np.hstack([res.real[:, miss], res.imag[:, miss]]))
            used += 2 * k
    return None if out is None else out[:, :used]


def wants_dense(n: int, k: int | None) -> bool:
    """Whether k eigenpairs (None: all) of an n-state pencil go to the dense solver."""
    return k is None or n <= DENSE_STATES or k >= DENSE_FRACTION * n


def ritz_first(n: int, k: int | None, sigma: complex) -> bool:
    """Whether the k pairs nearest `sigma` of an n-state pencil are tried on the Ritz basis
    first: the lowest pairs of a large model, not a dense query."""
    return not wants_dense(n, k) and n >= RITZ_STATES and abs(sigma) <= 1.0


def symmetric_part(K) -> sps.csr_matrix:
    """(K + K^T) / 2, or K itself when it is symmetric (no copy)."""
    K = sps.csr_matrix(K)
    return K if (K != K.T).nnz == 0 else ((K + K.T) / 2).tocsr()


def nearest(
    A,
    B,
    k: int | None,
    left: bool,
    sigma: complex = 0.0,
    retry_sigma: complex | None = None,
    blocks: tuple | None = None,
    ritz: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The k eigenpairs nearest `sigma` (None: all), by the cheaper solver for the size;
    every pair residual-checked. When Arnoldi fails there, it is tried once at `retry_sigma`
    (when given), then the dense solver. `blocks`: (M, Cs, K) of the state form when the
    caller has them; `ritz`: try the Ritz path first for the lowest pairs of a large model.
    Raises EigenError when a pair fails and no dense fallback fits."""
    n = A.shape[0]
    use_dense = wants_dense(n, k)
    if ritz and ritz_first(n, k, sigma):
        found = ritz_lowest(A, B, k, left, blocks)
        if found is not None:
            return found
    if not use_dense:
        for s in (sigma,) if retry_sigma is None else (sigma, retry_sigma):
            try:
                si = ShiftInvert(A, B, s, blocks)
                lam, R, L = si.eigs(k, left)
                ok = si.check.passed(lam, R, L, left)
                if ok.all():
                    return lam, R, L
                problem = f"{int((~ok).sum())} of {k} Arnoldi eigenpairs fail the residual check"
            except EigenError as exc:  # repeated eigenvalues at rest can stall ARPACK
                problem = str(exc)
        if n > DENSE_MAX:
            raise EigenError(f"{problem}; the {n}-state problem is too large for the dense fallback")
    lam, R, L = dense(A, B, left)
    finite = np.isfinite(lam)
    lam, R, L = lam[finite], R[:, finite], L[:, finite]
    ok = checked(A, B, lam, R, L, left)
    if not ok.all():
        worst = residuals(A, B, lam[~ok], R[:, ~ok]).max()
        raise EigenError(f"{int((~ok).sum())} eigenpairs fail the residual check (worst {worst:.1e})")
    if k is not None and k < len(lam):
        keep = np.argsort(np.abs(lam - sigma), kind="stable")[:k]
        lam, R, L = lam[keep], R[:, keep], L[:, keep]
    return lam, R, L
