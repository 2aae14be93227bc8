"""`response(...)`: choose the solver (exact LTI or time-varying; full or reduced) and run it."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps

from symrotor.analysis.modal import eigen, eigen_pencil
from symrotor.analysis.state import pencil, state_matrices
from symrotor.analysis.static import solve_static
from symrotor.assemble import NDN, System, assemble_system, dof_mask
from symrotor.model import DOF_NAMES, InputError, Rotor
from symrotor.response import integrate
from symrotor.response.crack_models import is_time_varying, time_varying
from symrotor.response.forcing import Forcing, Load, build_forcing
from symrotor.response.lti import full_response, initial_state, state_force
from symrotor.response.reduce import ModalBasis, modal_response, select
from symrotor.threads import limited_blas


@dataclass(frozen=True)
class ResponseResult:
    t: np.ndarray  # (nt,) s
    displacement: np.ndarray  # (nt, n_nodes, 5) [m, rad]
    method: str
    modes_kept: int | None
    cpu_time: float
    time_varying: bool
    notes: dict = field(default_factory=dict)
    velocity: np.ndarray | None = None  # (nt, n_nodes, 5) [m/s, rad/s] where the solver has it

    def series(self, node: int, dof: str) -> np.ndarray:
        return self.displacement[:, node - 1, DOF_NAMES.index(dof)]

    def columns(self) -> list[str]:
        n = self.displacement.shape[1]
        return [f"n{i + 1}_{d}" for i in range(n) for d in DOF_NAMES]

    def summary(self) -> dict:
        flat = self.displacement.reshape(len(self.t), -1)
        peaks = {c: float(np.max(np.abs(flat[:, j]))) for j, c in enumerate(self.columns())}
        return {"method": self.method, "modes_kept": self.modes_kept, "cpu_time": self.cpu_time,
                "time_varying": self.time_varying, "n_samples": len(self.t), "t_end": float(self.t[-1]),
                "peak": peaks, **self.notes}  # fmt: skip


STATIC_TOL = 0.02  # default reduced basis: static response at the loaded DOFs within 2 %


def default_basis(system: System, eig, forcing: Forcing, torsion: bool) -> ModalBasis:
    """Modes spanning the forcing: every mode with |lambda| <= 3 x the highest forcing
    frequency, then further modes (lowest first, whole conjugate pairs) until the modal static
    response at the loaded DOFs is within STATIC_TOL of the full one; with `torsion` (M_e
    coupling), the lowest torsional pair as well."""
    nf = len(system.free)
    lam = eig.lam
    order = np.argsort(np.abs(lam), kind="stable")
    load = forcing.constant + forcing.impulse + sum((np.abs(h) for h, _ in forcing.harmonics), np.zeros(system.ndof))
    loaded = np.flatnonzero(load[system.free])
    f = np.zeros(2 * nf)
    f[nf:] = load[system.free]
    target = solve_static(system, load)[system.free][loaded]
    contrib = np.real(eig.R[nf:][loaded] * (-(eig.L.T @ f) / lam)[None, :])  # (n_loaded, modes)
    keep: list[int] = [i for i in order if abs(lam[i]) <= 3.0 * forcing.max_frequency]
    for i in order:
        acc = contrib[:, keep].sum(axis=1) if keep else np.zeros(len(loaded))
        if np.linalg.norm(acc - target) <= STATIC_TOL * np.linalg.norm(target):
            break
        if i not in keep:
            keep.append(int(i))
    if torsion:
        phi = np.zeros(nf, bool)
        phi[dof_mask(system, "phi")] = True
        energy = np.abs(eig.R[nf:]) ** 2
        tors = [i for i in order if energy[phi, i].sum() > 0.5 * energy[:, i].sum()]
        keep += [i for i in tors[:2] if i not in keep]
    return select(eig, n_modes=None, cutoff=None, indices=keep)


def static_correction(system: System, basis: ModalBasis, forcing: Forcing, t: np.ndarray) -> np.ndarray:
    """Quasi-static contribution of the truncated modes: D f(t), D = B^-1 - R diag(-1/lam) L^T.

    D is linear, so it is applied once to the constant part and once to each harmonic's
    amplitude (real and imaginary parts), not at every sample."""
    nf = len(system.free)

    def residual(q: np.ndarray) -> np.ndarray:
        if not np.any(q):
            return np.zeros(nf)
        full = solve_static(system, q)[system.free]
        return full - basis.expand(-basis.reduce_vector(state_force(system, q)) / basis.lam)[nf:]

    out = np.broadcast_to(residual(forcing.constant), (len(t), nf)).copy()
    for qh, w in forcing.harmonics:
        rh = residual(qh.real) + 1j * residual(qh.imag)
        out += np.real(np.exp(1j * w * t)[:, None] * rh[None, :])
    return out


def sample_times(t_end: float, dt: float) -> np.ndarray:
    """0, dt, ..., t_end [s], checked: both > 0, dt <= t_end, at most 2e6 samples."""
    if not (np.isfinite(t_end) and t_end > 0):
        raise InputError("--t-end", str(t_end), "must be > 0")
    if not (np.isfinite(dt) and dt > 0):
        raise InputError("--dt", str(dt), "must be > 0")
    if dt > t_end:
        raise InputError("--dt", str(dt), f"is larger than --t-end {t_end}")
    n_steps = int(round(t_end / dt))
    if n_steps > 2_000_000:
        raise InputError("--dt", str(dt), f"gives {n_steps} samples; at most 2e6")
    return np.arange(n_steps + 1) * dt


@limited_blas
def response(rotor: Rotor, loads: list[Load], t_end: float, dt: float, method: str = "full",
             modes: int | None = None, correction: bool = False, speed: float | None = None) -> ResponseResult:  # fmt: skip
    """Time response to `loads` on [0, t_end] sampled every dt [s].

    method: "full" (exact discretization of the state-space model; Gauss-Legendre steps when the
    system is time-varying) or "reduced" (complex modal reduction with `modes` complex
    coordinates, default: the modes spanning the forcing spectrum).
    """
    t = sample_times(t_end, dt)
    if method not in ("full", "reduced"):
        raise InputError("--method", method, "expected 'full' or 'reduced'")
    w = rotor.speed if speed is None else speed
    t0 = time.process_time()
    vel = None
    system = assemble_system(rotor)
    forcing = build_forcing(system, loads, rotor)
    nf = len(system.free)
    tv_flag = is_time_varying(rotor)
    notes: dict = {}
    kept = None
    if not tv_flag:
        if method == "full":
            q = full_response(system, forcing, t, w)
            e, vel = q[:, nf:], q[:, :nf]
        else:
            eig = eigen(system, w)
            basis = select(eig, modes) if modes else default_basis(system, eig, forcing, False)
            A, _ = state_matrices(system, w)
            fc = state_force(system, forcing.constant)
            fh = [(state_force(system, h), om) for h, om in forcing.harmonics if om != 0]
            u0 = basis.reduce_vector(A @ initial_state(system, forcing))
            q = modal_response(basis, fc, fh, u0, t)
            e, vel = q[:, nf:], q[:, :nf]
            if correction:
                e = e + static_correction(system, basis, forcing, t)
            kept = basis.size
    else:
        tv = time_varying(rotor, w)
        q0 = initial_state(system, forcing)
        x0 = np.concatenate([q0[nf:], q0[:nf]])
        A0, B0 = pencil(*tv.mean)
        eig = eigen_pencil(sps.csr_matrix(A0), sps.csr_matrix(B0))
        ecc = any(s.eccentricity for s in rotor.shaft)
        basis = select(eig, modes) if modes else default_basis(system, eig, forcing, ecc)
        w_ref = float(np.abs(basis.lam).max())
        method_name = "Gauss-Legendre 2-stage, order 4" + ("" if method == "full" else " (modal)")
        notes["integrator"] = {"method": method_name, "substeps_per_sample": integrate.substeps(dt, w_ref),
                               "max_omega_h": integrate.H_OMEGA}  # fmt: skip
        if method == "full":
            e = integrate.full_time_varying(tv, forcing, t, x0, w_ref)
        else:
            u0 = basis.reduce_vector(A0 @ q0)
            e = integrate.reduced_time_varying(tv, basis, forcing, t, u0, w_ref)[:, nf:]
            kept = basis.size
    cpu = time.process_time() - t0
    def expand(x: np.ndarray) -> np.ndarray:
        out = np.zeros((len(t), system.ndof))
        out[:, system.free] = x
        if not np.all(np.isfinite(out)):
            raise RuntimeError("the response contains NaN or infinite values")
        return out.reshape(len(t), -1, NDN)

    return ResponseResult(t, expand(e), method, kept, cpu, tv_flag, notes,
                          None if vel is None else expand(vel))  # fmt: skip
