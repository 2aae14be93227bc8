"""Full-order time stepping, the way the paper's comparison solves the full model: 2-stage
Gauss-Legendre steps of the whole state space with a fixed number of substeps per sample
(time-invariant systems: the step matrix factorized once). `stepped` measures what the
complex modal reduction saves at matched accuracy (`symrotor reproduce`, `symrotor bench`);
`constant_steps` is also the full method's solver of time-invariant models too large for the
matrix exponential (`solve._lti_full`)."""

from __future__ import annotations

import time

import numpy as np

from symrotor.assembly import NDN, System, assemble_system
from symrotor.model import Rotor
from symrotor.threads import limited_blas
from symrotor.transient import integrate
from symrotor.transient.forcing import Forcing, Load, build_forcing
from symrotor.transient.lti import initial_state
from symrotor.transient.varying_system import is_time_varying, time_varying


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
        e = constant_steps(system, forcing, t, x0, substeps, rotor.speed)
    out = np.zeros((len(t), system.ndof))
    out[:, system.free] = e
    return out.reshape(len(t), -1, NDN), time.process_time() - t0


def constant_steps(
    system: System, forcing: Forcing, t: np.ndarray, x0: np.ndarray, substeps: int, speed: float
) -> np.ndarray:
    """Displacements (len(t), n_free) of the time-invariant system at `speed` [rad/s] by
    `substeps` Gauss-Legendre steps per sample of t, x0 = [e0; e0'] on the free DOFs: the step
    matrix factorized once (sparse above DENSE_STEPPING free DOFs)."""
    M, K = system.reduced("M"), system.reduced("K")
    Cs = (speed * system.reduced("G") + system.reduced("C")).tocsr()
    force = lambda times: forcing.at(times)[:, system.free]  # noqa: E731
    mats = (M.toarray(), Cs.toarray(), K.toarray()) if len(system.free) <= DENSE_STEPPING else (M, Cs, K)
    return integrate.gauss_legendre_full(lambda _t, _e: mats, force, t, x0, substeps, constant=True)


# free DOFs above which the constant step matrix is factorized sparse (measured, uniform shaft,
# 10^3 samples: equal at 100 DOFs, sparse 1.8x faster at 200 and 13x at 800)
DENSE_STEPPING = 100
