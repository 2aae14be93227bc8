"""Response histories in factored form, e[i, j] = sum_k P[i, k] Q[j, k].

A reduced response is a few time functions (modal or Ritz coordinates, the static
correction's 1, cos and sin) times as many shapes. Kept that way:

- one DOF's history costs nt x r (`column`), not the whole nt x n product;
- the norm of a history, or of the difference of two, costs (nt + n) r^2 (`norm`): with the
  thin QR factors Q = U R of the shapes, ||P Q^T|| = ||P R^T||, formed from the same columns
  as the explicit difference, so the cancellation of the modes two bases share is as exact
  as in the explicit difference;
- the nt x n array is formed only when it is read (`dense`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LowRank:
    """A real (nt, n) history P Q^T: time functions P (nt, r), shapes Q (n, r)."""

    P: np.ndarray
    Q: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return (self.P.shape[0], self.Q.shape[0])

    def __len__(self) -> int:
        return self.P.shape[0]

    @property
    def rank(self) -> int:
        return self.P.shape[1]

    def dense(self, cols: np.ndarray | slice | None = None) -> np.ndarray:
        """(nt, n) array (or only the columns `cols`)."""
        Q = self.Q if cols is None else self.Q[cols]
        return self.P @ Q.T

    def column(self, j: int) -> np.ndarray:
        """(nt,) history of one column."""
        return self.P @ self.Q[j]

    def columns(self, cols: np.ndarray | slice) -> LowRank:
        return LowRank(self.P, self.Q[cols])

    def plus(self, other: LowRank, sign: float = 1.0) -> LowRank:
        """self + sign * other (the columns side by side: nothing is formed)."""
        return LowRank(np.hstack([self.P, sign * other.P]), np.hstack([self.Q, other.Q]))

    def about(self, x: np.ndarray) -> LowRank:
        """self - x at every time, x (n,)."""
        return LowRank(np.hstack([self.P, -np.ones((len(self), 1))]), np.hstack([self.Q, x[:, None]]))

    def rows_placed(self, rows: np.ndarray, n: int) -> LowRank:
        """The history on n columns, these at `rows` and zeros elsewhere (free -> every DOF)."""
        Q = np.zeros((n, self.rank), dtype=self.Q.dtype)
        Q[rows] = self.Q
        return LowRank(self.P, Q)

    def norm(self) -> float:
        """Frobenius norm of P Q^T without forming it."""
        nt, n = self.shape
        r = self.rank
        if r == 0 or nt == 0 or n == 0:
            return 0.0
        if n <= r or nt <= r:
            return _blocked_norm(self.P, self.Q)
        Rq = np.linalg.qr(self.Q, mode="r")
        return float(np.linalg.norm(self.P @ Rq.T))

    def max_abs_bound(self) -> float:
        """An upper bound of max |e[i, j]| (Cauchy-Schwarz on the rows of P and Q)."""
        if self.rank == 0:
            return 0.0
        return float(np.sqrt(np.einsum("ij,ij->i", self.P, self.P).max() * np.einsum("ij,ij->i", self.Q, self.Q).max()))

    def max_abs(self, rows: int = 512) -> float:
        """max |e[i, j]|, a block of times at a time."""
        return max(
            (float(np.abs(self.P[i : i + rows] @ self.Q.T).max()) for i in range(0, len(self), rows)), default=0.0
        )

    def max_abs_columns(self, rows: int = 512) -> np.ndarray:
        """(n,) max over time of |e[:, j]|, a block of times at a time."""
        top = np.zeros(self.Q.shape[0])
        for i in range(0, len(self), rows):
            np.maximum(top, np.abs(self.P[i : i + rows] @ self.Q.T).max(axis=0), out=top)
        return top

    def all_finite(self) -> bool:
        return bool(np.all(np.isfinite(self.P)) and np.all(np.isfinite(self.Q)))


def _blocked_norm(P: np.ndarray, Q: np.ndarray, rows: int = 512) -> float:
    total = 0.0
    for i in range(0, len(P), rows):
        blk = P[i : i + rows] @ Q.T
        total += float(np.einsum("ij,ij->", blk, blk))
    return float(np.sqrt(total))


History = np.ndarray | LowRank


def dense(x: History) -> np.ndarray:
    return x.dense() if isinstance(x, LowRank) else x
