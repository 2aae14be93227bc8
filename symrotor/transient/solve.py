"""`response(...)`: choose the solver (exact LTI or time-varying; full or reduced) and run it."""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sps

from symrotor.analysis.eigensolve import state_operator
from symrotor.analysis.modal import eigen_pencil, rigid_count
from symrotor.analysis.state import pencil, state_matrices
from symrotor.analysis.static import solve_static
from symrotor.assembly import NDN, System, assemble_system, dof_mask
from symrotor.model import DOF_NAMES, InputError, Rotor
from symrotor.threads import limited_blas
from symrotor.transient import integrate
from symrotor.transient.basis_control import DEFAULT_TOL, check_tol, reduced_response
from symrotor.transient.crack_models import is_time_varying, time_varying
from symrotor.transient.forcing import Forcing, Load, build_forcing
from symrotor.transient.lti import full_response, initial_state
from symrotor.transient.reduce import ModalBasis, select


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
        from symrotor.io import channel_names

        return channel_names(self.displacement.shape[1])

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


MAX_SAMPLES = 2_000_000
MAX_RESULT_BYTES = 2 * 1024**3  # displacement and velocity histories of one response


def sample_times(t_end: float, dt: float, ndof: int = 0) -> np.ndarray:
    """0, dt, ..., t_end [s], checked: both > 0, dt <= t_end, at most MAX_SAMPLES samples, and
    (with `ndof`) histories of at most MAX_RESULT_BYTES."""
    if not (np.isfinite(t_end) and t_end > 0):
        raise InputError("t_end", str(t_end), "must be > 0")
    if not (np.isfinite(dt) and dt > 0):
        raise InputError("dt", str(dt), "must be > 0")
    if dt > t_end:
        raise InputError("dt", str(dt), f"is larger than t_end {t_end}")
    n_steps = int(round(t_end / dt))
    if n_steps > MAX_SAMPLES:
        raise InputError("dt", str(dt), f"gives {n_steps} samples; at most {MAX_SAMPLES:.0e}")
    need = (n_steps + 1) * ndof * 8 * 2
    if need > MAX_RESULT_BYTES:
        raise InputError("dt", str(dt), f"{n_steps + 1} samples of {ndof} DOFs need {need / 1024**3:.1f} GiB; "
                         f"at most {MAX_RESULT_BYTES / 1024**3:.0f} GiB: use a larger dt or a shorter t_end")  # fmt: skip
    return np.arange(n_steps + 1) * dt


@limited_blas
def response(rotor: Rotor, loads: list[Load], t_end: float, dt: float, method: str = "full",
             modes: int | None = None, correction: bool = True, speed: float | None = None,
             tol: float = DEFAULT_TOL) -> ResponseResult:  # fmt: skip
    """Time response to `loads` on [0, t_end] sampled every dt [s].

    method: "full" (exact discretization of the state-space model; Gauss-Legendre steps when the
    system is time-varying) or "reduced" (complex modal reduction on the fewest coordinates whose
    a-posteriori error estimate is within `tol`, or exactly `modes` complex coordinates; with
    `correction`, the truncated modes' static part is added).
    """
    if method not in ("full", "reduced"):
        raise InputError("method", method, "expected 'full' or 'reduced'")
    tol = check_tol(tol)
    t = sample_times(t_end, dt, 5 * rotor.n_nodes)
    w = rotor.speed if speed is None else speed
    t0 = time.process_time()
    system = assemble_system(rotor)
    forcing = build_forcing(system, loads, rotor)
    tv_flag = is_time_varying(rotor)
    notes: dict = {}
    small = 0 < 2 * len(system.free) <= STABILITY_STATES
    lam = None
    if not tv_flag and small:
        lam = np.linalg.eigvals(state_operator(*state_matrices(system, w)))
    unstable = least_stable(lam, rigid_count(system)) if lam is not None else None
    if unstable is not None:
        warnings.warn(f"{rotor.source}: the rotor is unstable at {w:g} rad/s: the mode at {unstable[0]:.6g} rad/s "
                      f"has log dec {unstable[1]:.4g}; its response grows without bound", stacklevel=2)  # fmt: skip
        notes["unstable_mode"] = {"frequency": unstable[0], "log_dec": unstable[1]}
    with np.errstate(over="ignore", invalid="ignore"):
        if not tv_flag:
            e, vel, kept = _time_invariant(system, forcing, t, w, method, modes, correction, tol, notes)
        else:
            e, vel, kept = _time_varying(rotor, system, forcing, t, w, method, modes, notes)
    cpu = time.process_time() - t0
    if not np.all(np.isfinite(e)) or np.abs(e).max() > MAX_DISPLACEMENT:
        grow = "" if unstable is None else f" (unstable mode at {unstable[0]:.6g} rad/s, log dec {unstable[1]:.4g})"
        raise InputError("t_end", f"{t_end:g}", f"the response grows beyond {MAX_DISPLACEMENT:g} m or rad{grow}: "
                         "the model is unstable at this speed; stabilize it or shorten t_end")  # fmt: skip

    def expand(x: np.ndarray) -> np.ndarray:
        out = np.zeros((len(t), system.ndof))
        out[:, system.free] = x
        return out.reshape(len(t), -1, NDN)

    return ResponseResult(t, expand(e), method, kept, cpu, tv_flag, notes,
                          None if vel is None else expand(vel))  # fmt: skip


MAX_DISPLACEMENT = 1e3  # [m or rad]: beyond it a linear rotor model has long stopped meaning anything
STABILITY_STATES = 4000  # largest full-order state space whose spectrum is checked before integrating


def least_stable(eigenvalues: np.ndarray, n_rigid: int = 0) -> tuple[float, float] | None:
    """(frequency [rad/s], log dec) of the least stable mode when some mode grows, else None;
    the `n_rigid` eigenvalues of smallest |lambda| (rigid-body motion) are left out."""
    eigenvalues = eigenvalues[np.isfinite(eigenvalues)]
    eigenvalues = eigenvalues[np.argsort(np.abs(eigenvalues))[n_rigid:]]
    lam = eigenvalues[np.argmax(eigenvalues.real)] if len(eigenvalues) else 0.0
    if not len(eigenvalues) or lam.real <= 1e-9 * max(abs(lam), 1.0):
        return None
    wd = abs(lam.imag)
    return float(wd), float(-2 * np.pi * lam.real / wd) if wd > 0 else float("-inf")


def _time_invariant(system: System, forcing: Forcing, t: np.ndarray, w: float, method: str, modes: int | None,
                    correction: bool, tol: float, notes: dict) -> tuple[np.ndarray, np.ndarray, int | None]:  # fmt: skip
    """Exact LTI solution, full order (expm) or on an error-controlled complex modal basis:
    (e, e', modes kept)."""
    nf = len(system.free)
    if method == "full":
        q = full_response(system, forcing, t, w)
        return q[:, nf:], q[:, :nf], None
    red = reduced_response(system, forcing, t, w, tol, modes, correction)
    notes["error_estimate"] = red.error_estimate
    notes["tol"] = tol
    notes["static_correction"] = correction
    return red.e, red.v, red.size


def _time_varying(rotor: Rotor, system: System, forcing: Forcing, t: np.ndarray, w: float, method: str,
                  modes: int | None, notes: dict) -> tuple[np.ndarray, None, int | None]:  # fmt: skip
    """Gauss-Legendre steps of the time-varying model, full order or projected: (e, None, kept)."""
    nf = len(system.free)
    dt = float(t[1] - t[0]) if len(t) > 1 else float(t[0])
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
        return integrate.full_time_varying(tv, forcing, t, x0, w_ref), None, None
    u0 = basis.reduce_vector(A0 @ q0)
    return integrate.reduced_time_varying(tv, basis, forcing, t, u0, w_ref)[:, nf:], None, basis.size
