"""Derivatives of the complex mode shapes with respect to a crack's x [m], depth a/D and
angle [deg].

Each mode's state eigenvector r (of (lambda A + B) r = 0) is normalized so that its largest
displacement entry k is 1. Differentiating the eigenproblem and the normalization gives one
bordered linear system per mode and parameter (Nelson's method, in state space):

    [[lambda A + B, A r], [e_k^T, 0]] [dr; d lambda] = [-(lambda dA + dB) r; 0],

exact for a simple eigenvalue and needing no other modes. (dA, dB) come from the generated
derivative kernel (`sensitivity.global_derivatives`). The d lambda found here equals
the eigenvalue perturbation of `sensitivity`, which the tests check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from symrotor.analysis.modal import oscillating
from symrotor.analysis.state import state_matrices
from symrotor.detect.sensitivity import PARAMS, at_crack, state_derivatives
from symrotor.model import Rotor
from symrotor.results import Result
from symrotor.threads import limited_blas


@dataclass(frozen=True, repr=False)
class ShapeSensitivity(Result):
    speed: float
    frequencies: np.ndarray  # (n,) damped natural frequencies [rad/s]
    shapes: np.ndarray  # (n, ndof) complex displacement shapes, largest entry = 1
    derivative: np.ndarray  # (n, ndof, 3) d shape / d (x [1/m], depth [-], angle [1/deg])
    d_eigenvalue: np.ndarray  # (n, 3) complex d lambda / d (x, depth, angle)
    reference_dof: np.ndarray  # (n,) all-DOF index held at 1 by the normalization

    def as_dict(self) -> dict:
        def cplx(a: np.ndarray) -> list:
            return [[float(z.real), float(z.imag)] for z in a]

        return {
            "speed": self.speed,
            "parameters": list(PARAMS),
            "normalization": "largest displacement entry = 1",
            "modes": [
                {
                    "frequency": float(f),
                    "d_frequency": dict(zip(PARAMS, map(float, dl.imag), strict=True)),
                    "reference_dof": int(k),
                    "shape": cplx(s),
                    "d_shape": {p: cplx(d[:, j]) for j, p in enumerate(PARAMS)},
                }
                for f, dl, k, s, d in zip(
                    self.frequencies, self.d_eigenvalue, self.reference_dof, self.shapes, self.derivative, strict=True
                )
            ],
        }

    def rows(self) -> list[dict]:
        return [
            {
                "mode": k + 1,
                "frequency": float(f),
                **{f"d_frequency_{p}": float(dl[j].imag) for j, p in enumerate(PARAMS)},
            }
            for k, (f, dl) in enumerate(zip(self.frequencies, self.d_eigenvalue, strict=True))
        ]

    def _summary(self) -> str:
        return f"{len(self.frequencies)} mode shapes at {self.speed:g} rad/s, d/d(x, depth, angle)"


@limited_blas
def shape_sensitivity(rotor: Rotor, speed: float | None = None, n_modes: int | None = None) -> ShapeSensitivity:
    """d(mode shape)/d(crack x, depth, angle) of the lowest `n_modes` oscillating modes."""
    w, system, dmat, eig = at_crack(rotor, speed, left=False)
    A, B = (x.toarray() for x in state_matrices(system, w))
    nf, n = len(system.free), 2 * len(system.free)
    dAB = [state_derivatives(dmat, j, w) for j in range(3)]
    keep = oscillating(eig, n_modes)
    shapes = np.zeros((len(keep), system.ndof), complex)
    deriv = np.zeros((len(keep), system.ndof, 3), complex)
    dlam = np.zeros((len(keep), 3), complex)
    ref = np.zeros(len(keep), int)
    for m, i in enumerate(keep):
        lam = eig.lam[i]
        k = int(np.argmax(np.abs(eig.R[nf:, i])))
        r = eig.R[:, i] / eig.R[nf + k, i]
        border = np.zeros((n + 1, n + 1), complex)
        border[:n, :n] = lam * A + B
        border[:n, n] = A @ r
        border[n, nf + k] = 1.0
        rhs = np.zeros((n + 1, 3), complex)
        for j, (dA, dB) in enumerate(dAB):
            rhs[:n, j] = -(lam * dA + dB) @ r
        sol = np.linalg.solve(border, rhs)
        shapes[m] = system.expand(r[nf:])
        deriv[m][system.free] = sol[nf:n]
        dlam[m] = sol[n]
        ref[m] = int(system.free[k])
    return ShapeSensitivity(float(w), np.array([eig.lam[i].imag for i in keep]), shapes, deriv, dlam, ref)


__all__ = ["ShapeSensitivity", "shape_sensitivity"]
