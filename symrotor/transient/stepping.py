"""Full-order time stepping, the way the paper's comparison solves the full model: 2-stage
Gauss-Legendre steps of the whole state space with a fixed number of substeps per sample
(time-invariant systems: the step matrix factorized once). Used to measure what the complex
modal reduction saves at matched accuracy (`symrotor reproduce`, `symrotor bench`)."""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from symrotor.assembly import NDN, assemble_system
from symrotor.model import Rotor
from symrotor.threads import limited_blas
from symrotor.transient import integrate
from symrotor.transient.crack_models import is_time_varying, time_varying
from symrotor.transient.forcing import Load, build_forcing
from symrotor.transient.lti import initial_state


@limited_blas
def stepped(rotor: Rotor, loads: list[Load], t: np.ndarray, substeps: int) -> tuple[np.ndarray, float]:
    """(displacements (len(t), n_nodes, 5) [m, rad], CPU seconds) of the full model by `substeps`
    Gauss-Legendre steps per sample interval of t (uniform, from 0)."""
    t0 = time.process_time()
    system = assemble_system(rotor).at_speed(rotor.speed)
    forcing = build_forcing(system, loads, rotor)
    nf = len(system.free)
    q0 = initial_state(system, forcing)
    x0 = np.concatenate([q0[nf:], q0[:nf]])
    if is_time_varying(rotor):
        tv = time_varying(rotor, rotor.speed)
        e = integrate.full_time_varying(tv, forcing, t, x0, substeps)
    else:
        M, K = system.reduced("M"), system.reduced("K")
        Cs = (rotor.speed * system.reduced("G") + system.reduced("C")).tocsr()
        force = lambda times: forcing.at(times)[:, system.free]  # noqa: E731
        if nf <= DENSE_STEPPING:
            dense = M.toarray(), Cs.toarray(), K.toarray()
            e = integrate.gauss_legendre_full(lambda _t, _e: dense, force, t, x0, substeps, constant=True)
        else:
            e = sparse_steps(M, Cs, K, force, t, x0, substeps)
    out = np.zeros((len(t), system.ndof))
    out[:, system.free] = e
    return out.reshape(len(t), -1, NDN), time.process_time() - t0


DENSE_STEPPING = 1500  # free DOFs above which the constant step matrix is factorized sparse


def sparse_steps(M, Cs, K, force, t: np.ndarray, x0: np.ndarray, m: int) -> np.ndarray:
    """Displacements (len(t), n) of M e'' + Cs e' + K e = F (sparse, constant) by m Gauss-Legendre
    steps per sample: the 2n stage-acceleration matrix (`integrate.acceleration_matrix`, here
    assembled sparse) factorized once (SuperLU), then two sparse products and one solve a step."""
    n = M.shape[0]
    h = float(t[1] - t[0]) / m
    A = np.array(integrate.GAUSS_A)
    A2 = A @ A
    rows = []
    for i in range(2):
        row = [(h * A[i, j]) * Cs + (h * h * A2[i, j]) * K for j in range(2)]
        row[i] = row[i] + M
        rows.append(row)
    B = sps.bmat(rows, format="csc")
    lu = spla.splu(B)
    c = np.array(integrate.GAUSS_C)
    e, v = x0[:n].astype(float).copy(), x0[n:].astype(float).copy()
    out = np.empty((len(t), n))
    out[0] = e
    for k in range(1, len(t)):
        forces = force(t[k - 1] + (np.arange(m)[:, None] + c[None, :]).ravel() * h).reshape(m, 2, n)
        for j in range(m):
            Cv, Ke, Kv = Cs @ v, K @ e, K @ v
            rhs = np.concatenate([forces[j, i] - Cv - Ke - (c[i] * h) * Kv for i in range(2)])
            kv = lu.solve(rhs).reshape(2, n)
            e = e + h * v + 0.5 * h * h * (A.sum(axis=0) @ kv)
            v = v + 0.5 * h * (kv[0] + kv[1])
        out[k] = e
    return out
