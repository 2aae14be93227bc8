"""State-space form of the paper (Eqs 19-20): A q' + B q = f, q = [e'; e].

    A = [[0, M], [M, Cs]],  B = [[-M, 0], [0, K]],  Cs = W G + C,  f = [0; Q].
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sps

from symrotor.assembly import System


def state_matrices(system: System, speed: float | None = None) -> tuple[sps.csr_matrix, sps.csr_matrix]:
    """(A, B) on the free DOFs at spin speed `speed` [rad/s] (default: the rotor's)."""
    w = system.speed if speed is None else speed
    M, K = system.reduced("M"), system.reduced("K")
    Cs = w * system.reduced("G") + system.reduced("C")
    Z = sps.csr_matrix(M.shape)
    A = sps.bmat([[Z, M], [M, Cs]], format="csr")
    B = sps.bmat([[-M, None], [None, K]], format="csr")
    return A, B


def pencil(M: np.ndarray, Cs: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dense (A, B) of the same form from given free-DOF matrices (Cs = W G + C)."""
    Z = np.zeros_like(M)
    return np.block([[Z, M], [M, Cs]]), np.block([[-M, Z], [Z, K]])
