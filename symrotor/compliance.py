"""Crack flexibility of a transverse surface crack (Papadopoulos & Dimarogonas; paper App. A).

    pi E R^3 c / (1 - nu^2) = 32 int int  a (1 - x^2) F^2(a / h) da dx     (bars: / R)
    F(s) = sqrt(tan(l)/l) [0.923 + 0.199 (1 - sin l)^4] / cos l,  l = pi s / 2,
    h = 2 sqrt(R^2 - x^2) the local strip height,
integrated over the crack area: a straight front at depth a = delta D from the surface,
|x| <= b = sqrt(R^2 - (R - a)^2), 0 <= alpha <= sqrt(R^2 - x^2) - (R - a).
This is the compliance of bending whose moment vector lies along the crack front (it opens
the crack); the other bending and coupled terms are not modelled (docs/derivation.md).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import integrate

# Beyond a/D = 0.5 the crack front passes the shaft centre and the outer strips are cut
# through (alpha/h -> 1, where F is singular): the strip model is extrapolated there.
# Results are still computed (as the literature's curves are); the model warns.
RELIABLE_DEPTH = 0.5


def _F(s: float) -> float:
    lam = np.pi * s / 2
    return np.sqrt(np.tan(lam) / lam) * (0.923 + 0.199 * (1 - np.sin(lam)) ** 4) / np.cos(lam)


@lru_cache(maxsize=4096)
def dimensionless_compliance(depth: float) -> float:
    """c_bar = c E R^3 / (1 - nu^2) for crack depth a/D = depth in (0, 1), by adaptive quadrature."""
    depth = float(depth)
    if not 0.0 < depth < 1.0:
        raise ValueError(f"crack depth a/D must be in (0, 1), got {depth}")
    a = 2.0 * depth  # a / R
    b = np.sqrt(1.0 - (1.0 - a) ** 2)

    def inner(x: float) -> float:
        h = 2.0 * np.sqrt(1.0 - x * x)
        top = np.sqrt(1.0 - x * x) - (1.0 - a)
        if top <= 0.0:
            return 0.0
        top = min(top, h * (1.0 - 1e-12))
        res = integrate.quad(lambda al: al * (1 - x * x) * _F(al / h) ** 2, 0.0, top,
                             epsabs=1e-14, epsrel=1e-12, limit=200, full_output=1)  # fmt: skip
        return res[0]

    res = integrate.quad(inner, -b, b, epsabs=1e-14, epsrel=1e-12, limit=200, full_output=1)
    return 32.0 / np.pi * res[0]


def crack_compliance(depth: float, diameter: float, E: float, nu: float) -> float:
    """c [1/(N m)]: slope jump per unit bending moment, for depth a/D, diameter D [m], E [Pa]."""
    R = diameter / 2.0
    return dimensionless_compliance(depth) * (1.0 - nu * nu) / (E * R**3)
