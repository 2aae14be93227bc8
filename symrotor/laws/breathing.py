"""Breathing laws: how open a crack is, 0 (closed) to 1 (open), from its angle or the response.

A law is registered in `LAWS`; the rotor file's `crack.model` (alias `breathing`) is validated
against its keys, and every analysis (time integration, harmonic balance, Floquet) asks the law,
never its name. A law sees, per time sample,
    theta     the crack's angle [rad]: its front normal n = (cos theta, sin theta) in (Y, Z),
    kn, kt    the crack element's bending curvature along n and across it, as the rotation
              differences over the element [rad] (kn = n . psi, psi = (gamma, -beta)),
and returns the open fraction f. Mass and gyroscopic terms keep their open-crack values; the
stiffness change of crack i is f_i dK_i(theta_i) (`symrotor.transient.varying_system`).

  open   — f = 1, always open: the paper's model.
  cosine — f = (1 + cos theta) / 2, driven by the angle: fully open when the crack faces +Y
           (theta = 0), closed at 180 deg; the weight-dominated breathing of Mayes & Davies
           (1984, J. Vib. Acoust. Stress Reliab. Des. 106) for a load along -Y.
  switch — f = 1 while the curvature puts the crack (on the -n surface) in tension, kn > 0,
           else 0: the hinge model of Gasch (1976, J. Sound Vib. 47; 1993, J. Sound Vib. 160),
           driven by the response; not differentiable.
  moment — f = (1 + kn / |k|) / 2, |k| = sqrt(kn^2 + kt^2): Mayes' cosine law with the angle
           between the crack and the bending moment taken from the response, so it follows
           whatever bends the shaft (weight, unbalance, transients); smooth but at |k| = 0,
           where the crack is taken open (Penny & Friswell 2002, Key Eng. Mater. 204-205,
           compare it with the switch).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

Fraction = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
Gradient = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class BreathingLaw:
    """One law: `fraction(theta, kn, kt)` (arrays of one shape -> f of that shape) and, for a
    smooth response-driven law, `gradient(theta, kn, kt)` -> (df/dkn, df/dkt)."""

    name: str
    driver: str  # "none", "angle" or "response"
    fraction: Fraction
    gradient: Gradient | None
    source: str

    @property
    def response_driven(self) -> bool:
        """True when the law reads the response (the system is then nonlinear)."""
        return self.driver == "response"

    @property
    def time_varying(self) -> bool:
        """True when f can change within a run (angle- or response-driven)."""
        return self.driver != "none"


def _open(theta, kn, kt):
    return np.ones(np.shape(theta))


def _cosine(theta, kn, kt):
    return 0.5 * (1.0 + np.cos(theta))


def _switch(theta, kn, kt):
    return (np.asarray(kn) > 0).astype(float)


def _moment(theta, kn, kt):
    kn, kt = np.asarray(kn, dtype=float), np.asarray(kt, dtype=float)
    size = np.hypot(kn, kt)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(size > 0, 0.5 * (1.0 + kn / size), 1.0)


def _moment_gradient(theta, kn, kt):
    kn, kt = np.asarray(kn, dtype=float), np.asarray(kt, dtype=float)
    size = np.hypot(kn, kt)
    with np.errstate(invalid="ignore", divide="ignore"):
        s3 = np.where(size > 0, 0.5 / size**3, 0.0)
    return kt * kt * s3, -kn * kt * s3


LAWS: dict[str, BreathingLaw] = {
    law.name: law
    for law in (
        BreathingLaw("open", "none", _open, None, "Mohiuddin & Khulief (2002): the crack stays open"),
        BreathingLaw("cosine", "angle", _cosine, None, "Mayes & Davies (1984)"),
        BreathingLaw("switch", "response", _switch, None, "Gasch (1976, 1993)"),
        BreathingLaw("moment", "response", _moment, _moment_gradient, "Mayes & Davies (1984); Penny & Friswell (2002)"),
    )
}
DEFAULT = "open"


def law(name: str) -> BreathingLaw:
    """The registered law `name` (KeyError naming the registered ones)."""
    try:
        return LAWS[name]
    except KeyError:
        raise KeyError(f"no breathing law {name!r} (registered: {', '.join(LAWS)})") from None


def curvatures(theta: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(kn, kt) from the crack element's rotations q = [..., (gamma1, gamma2, beta1, beta2)]:
    psi = (gamma, -beta) differenced over the element, along n and across it."""
    c, s = np.cos(theta), np.sin(theta)
    d_y, d_z = q[..., 1] - q[..., 0], q[..., 3] - q[..., 2]
    return c * d_y - s * d_z, -s * d_y - c * d_z


def curvature_jacobians(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """d kn / d q and d kt / d q, (..., 4) each, q = (gamma1, gamma2, beta1, beta2)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([-c, c, s, -s], axis=-1), np.stack([s, -s, c, -c], axis=-1)
