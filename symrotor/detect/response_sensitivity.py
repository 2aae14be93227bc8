"""Derivatives of a time response with respect to a crack's x [m], depth a/D and angle [deg].

The time-invariant model A q' + B q = f (q = [e'; e], f independent of the crack) is
differentiated: s = dq/dp obeys A s' + B s = -(dA q' + dB q). Both are solved exactly at the
samples, as in `response.lti`:

    q_k = Phi^k h_0 + q_p(t_k),      s_k = g_k + s_p(t_k),
    h_{k+1} = Phi h_k,               g_{k+1} = Phi g_k + Phi' h_k,

with Phi = expm(S dt), S = -A^-1 B, and Phi' = the Frechet derivative of expm at S dt in the
direction dS dt, dS = -A^-1 (dB + dA S): the lower left block of expm([[S, 0], [dS, S]] dt)
(Van Loan), computed balanced like Phi. The particular parts follow
from differentiating their own equations: B s_c = -dB q_c for the constant part,
(i w A + B) s_h = -(i w dA + dB) q_h for each harmonic, and an impulse's initial velocity
M^-1 P gives s_0 = -M^-1 dM M^-1 P. (dA, dB) come from the generated derivative kernel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from symrotor.analysis.eigensolve import state_operator
from symrotor.analysis.state import state_matrices
from symrotor.analysis.static import solve_static
from symrotor.detect.sensitivity import PARAMS, global_derivatives, state_derivatives
from symrotor.model import DOF_NAMES, Rotor
from symrotor.results import Result
from symrotor.threads import limited_blas
from symrotor.transient.forcing import Load, build_forcing
from symrotor.transient.lti import evaluate_particular, expm_balanced, initial_state, particular
from symrotor.transient.varying_system import is_time_varying


@dataclass(frozen=True, repr=False)
class ResponseSensitivity(Result):
    t: np.ndarray  # (nt,) s
    displacement: np.ndarray  # (nt, n_nodes, 5) [m, rad]
    derivative: np.ndarray  # (nt, n_nodes, 5, 3) d displacement / d (x [m], depth [-], angle [deg])

    def series(self, node: int, dof: str) -> tuple[np.ndarray, np.ndarray]:
        """(displacement (nt,), derivative (nt, 3)) of one DOF."""
        j = DOF_NAMES.index(dof)
        return self.displacement[:, node - 1, j], self.derivative[:, node - 1, j, :]

    def columns(self) -> list[str]:
        n = self.displacement.shape[1]
        from symrotor.io import channel_names

        return [f"d{p}_{c}" for p in PARAMS for c in channel_names(n)]

    def table(self) -> np.ndarray:
        """(nt, 3 x n_nodes x 5): the derivatives, parameter-major, in `columns()` order."""
        nt = len(self.t)
        return np.moveaxis(self.derivative, 3, 1).reshape(nt, -1)

    def as_dict(self) -> dict:
        peak = np.abs(self.derivative).max(axis=(0, 1, 2))
        return {
            "n_samples": len(self.t),
            "t_end": float(self.t[-1]),
            "parameters": list(PARAMS),
            "largest_derivative": dict(zip(PARAMS, map(float, peak), strict=True)),
        }

    def rows(self) -> list[dict]:
        cols = self.columns()
        return [
            {"t": float(t), **dict(zip(cols, map(float, row), strict=True))}
            for t, row in zip(self.t, self.table(), strict=True)
        ]

    def _summary(self) -> str:
        return f"{len(self.t)} samples to {self.t[-1]:g} s, d/d(x, depth, angle)"


@limited_blas
def response_sensitivity(
    rotor: Rotor, loads: list[Load], t: np.ndarray, speed: float | None = None, params: tuple[int, ...] = (0, 1, 2)
) -> ResponseSensitivity:
    """Response at the uniformly spaced times t (t[0] = 0) and its derivatives w.r.t. the crack
    parameters `params` (indices into x, depth, angle; the others are returned as 0)."""
    if not rotor.crack:
        raise ValueError("the rotor has no [[crack]]: sensitivities are taken at a crack")
    if is_time_varying(rotor):
        raise ValueError("response sensitivities need a time-invariant model (open crack, no eccentricity)")
    w = rotor.speed if speed is None else speed
    system, dmat = global_derivatives(rotor)
    forcing = build_forcing(system, loads, rotor)
    nf, nt = len(system.free), len(t)
    As, Bs = state_matrices(system, w)
    A, B = As.toarray(), Bs.toarray()
    S = state_operator(As, Bs)
    dt = float(t[1] - t[0]) if nt > 1 else 0.0
    qc, harm = particular(system, forcing, w, As, Bs)
    qp = evaluate_particular(qc, harm, t)
    q0 = initial_state(system, forcing)
    h = q0 - qp[0]
    Phi = expm_balanced(S * dt)
    g = np.zeros((2 * nf, 3))
    sp = np.zeros((nt, 2 * nf, 3))
    dPhi = np.zeros((3, 2 * nf, 2 * nf))
    Mf = system.reduced("M").toarray()
    for j in params:
        dA, dB = state_derivatives(dmat, j, w)
        dS = -np.linalg.solve(A, dB + dA @ S)
        dPhi[j] = expm_balanced(np.block([[S, np.zeros_like(S)], [dS, S]]) * dt)[2 * nf :, : 2 * nf]
        dqc = np.zeros(2 * nf)
        if np.any(qc):
            rhs = np.zeros(system.ndof)
            rhs[system.free] = -(dB[nf:, nf:] @ qc[nf:])
            dqc[nf:] = solve_static(system, rhs)[system.free]
        dharm = [(np.linalg.solve(1j * om * A + B, -(1j * om * dA + dB) @ qh), om) for qh, om in harm]
        sp[:, :, j] = evaluate_particular(dqc, dharm, t)
        ds0 = np.zeros(2 * nf)
        ds0[:nf] = -np.linalg.solve(Mf, dA[nf:, :nf] @ q0[:nf])
        g[:, j] = ds0 - sp[0, :, j]
    q = np.empty((nt, 2 * nf))
    s = np.empty((nt, 2 * nf, 3))
    for k in range(nt):
        q[k] = h + qp[k]
        s[k] = g + sp[k]
        g = Phi @ g + np.einsum("jab,b->aj", dPhi, h)
        h = Phi @ h
    disp = np.zeros((nt, system.ndof))
    disp[:, system.free] = q[:, nf:]
    der = np.zeros((nt, system.ndof, 3))
    der[:, system.free] = s[:, nf:]
    n_nodes = system.ndof // len(DOF_NAMES)
    return ResponseSensitivity(t, disp.reshape(nt, n_nodes, -1), der.reshape(nt, n_nodes, -1, 3))


__all__ = ["ResponseSensitivity", "response_sensitivity"]
