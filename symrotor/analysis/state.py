"""State-space form of the paper (Eqs 19-20): A q' + B q = f, q = [e'; e].

A = [[0, M], [M, Cs]],  B = [[-M, 0], [0, K]],  Cs = W G + C,  f = [0; Q].
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sps

from symrotor.assembly import System


def state_matrices(system: System, speed: float | None = None) -> tuple[sps.csr_matrix, sps.csr_matrix]:
    """(A, B) on the free DOFs at spin speed `speed` [rad/s] (default: the rotor's)."""
    return state_pencil(*state_blocks_of(system, speed))


def state_blocks_of(system: System, speed: float | None = None) -> tuple:
    """(M, Cs, K) on the free DOFs at spin speed `speed` [rad/s], Cs = W G + C (sparse)."""
    w = system.speed if speed is None else speed
    system = system.at_speed(w)  # speed-dependent bearings
    return system.reduced("M"), (w * system.reduced("G") + system.reduced("C")).tocsr(), system.reduced("K")


def state_pencil(M, Cs, K) -> tuple[sps.csr_matrix, sps.csr_matrix]:
    """Sparse (A, B) of the state form from the free-DOF blocks."""
    n = M.shape[0]
    A = block_csr([(M, 0, n), (M, n, 0), (Cs, n, n)], 2 * n)
    B = block_csr([(-M, 0, 0), (K, n, n)], 2 * n)
    return A, B


def block_csr(blocks: list[tuple], size: int) -> sps.csr_matrix:
    """A size x size CSR matrix from (sparse block, row offset, column offset) entries (one COO
    concatenation: sps.bmat's general checks cost more than the solve on small rotors)."""
    coo = [(b.tocoo(), r, c) for b, r, c in blocks]
    rows = np.concatenate([m.row + r for m, r, _ in coo])
    cols = np.concatenate([m.col + c for m, _, c in coo])
    data = np.concatenate([m.data for m, _, _ in coo])
    return sps.csr_matrix((data, (rows, cols)), shape=(size, size))


def pencil(M: np.ndarray, Cs: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dense (A, B) of the same form from given free-DOF matrices (Cs = W G + C)."""
    Z = np.zeros_like(M)
    return np.block([[Z, M], [M, Cs]]), np.block([[-M, Z], [Z, K]])
