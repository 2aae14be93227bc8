"""Crack flexibility laws: depth a/D -> dimensionless compliance c_bar and its depth derivative.

A law is registered in `LAWS` with the depth range where it is defined; the rotor file and the
detection tools validate against that range, and nothing outside it is ever evaluated.

Papadopoulos & Dimarogonas (paper App. A), a straight-fronted surface crack in a circular
shaft, strip by strip (Tada's edge-cracked strip in bending):

    pi E R^3 c / (1 - nu^2) = 32 int int  a (1 - x^2) F^2(a / h) da dx     (bars: / R)
    F(s) = sqrt(tan(l)/l) [0.923 + 0.199 (1 - sin l)^4] / cos l,  l = pi s / 2,

h = 2 sqrt(1 - x^2) the strip height, 0 <= a <= top(x) = sqrt(1 - x^2) - (1 - 2 delta).
With a = h s the inner integral is h^2 (1 - x^2) Phi(u), Phi(u) = int_0^u s F(s)^2 ds and
u = top / h, so c_bar is one smooth outer integral of a tabulated-free 1-D function.

Range: the integral exists for delta <= 0.5 only. Deeper, the front passes the centre and the
strips with |x| near sqrt(1 - (2 delta - 1)^2) are cut almost through (u -> 1, where
F^2 ~ (1 - u)^-3), so the outer integral diverges: the strip model gives no finite
compliance there, and earlier numbers beyond 0.5 were quadrature artefacts. Deeper cracks
are refused. This is the compliance of bending whose moment vector lies along the crack
front (it opens the crack); the other bending and coupled terms are not modelled.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy import integrate


def strip_factor_squared(s: float | np.ndarray) -> float | np.ndarray:
    """F(s)^2 of Tada's edge-cracked strip in bending, s = crack depth / strip height."""
    lam = np.pi * s / 2
    return np.tan(lam) / lam * ((0.923 + 0.199 * (1 - np.sin(lam)) ** 4) / np.cos(lam)) ** 2


def _Phi(u: float) -> float:
    """int_0^u s F(s)^2 ds."""
    if u <= 0.0:
        return 0.0
    return integrate.quad(lambda s: s * strip_factor_squared(s), 0.0, u, epsabs=0.0, epsrel=1e-13, limit=100)[0]


def _strip_integral(depth: float, integrand) -> float:
    """2 int_0^b integrand(r, u) dx over the cracked strips, r = sqrt(1 - x^2), u = top / h."""
    a = 2.0 * depth  # a / R
    b = np.sqrt(1.0 - (1.0 - a) ** 2)

    def g(x: float) -> float:
        r = np.sqrt(1.0 - x * x)
        return integrand(r, 0.5 - (1.0 - a) / (2.0 * r))

    return 2.0 * integrate.quad(g, 0.0, b, epsabs=0.0, epsrel=1e-12, limit=100)[0]


def _check(depth: float, law: CrackLaw) -> float:
    depth = float(depth)
    if not 0.0 < depth <= law.max_depth:
        raise ValueError(f"crack depth a/D must be in (0, {law.max_depth}] for the {law.name} law, got {depth}")
    return depth


@lru_cache(maxsize=4096)
def _pd_compliance(depth: float) -> float:
    depth = _check(depth, PAPADOPOULOS_DIMAROGONAS)
    # inner integral h^2 (1 - x^2) Phi(u), h = 2 r, 1 - x^2 = r^2
    return 32.0 / np.pi * _strip_integral(depth, lambda r, u: 4.0 * r**4 * _Phi(u))


@lru_cache(maxsize=4096)
def _pd_derivative(depth: float) -> float:
    depth = _check(depth, PAPADOPOULOS_DIMAROGONAS)
    # d/d delta = 2 d/da; the edges (u = 0) contribute nothing; du/da = 1 / (2 r), Phi'(u) = u F(u)^2
    return (
        2.0
        * 32.0
        / np.pi
        * _strip_integral(depth, lambda r, u: 4.0 * r**4 * u * strip_factor_squared(u) / (2.0 * r) if u > 0 else 0.0)
    )


@dataclass(frozen=True)
class CrackLaw:
    """A compliance law: c_bar(depth) = c E R^3 / (1 - nu^2) and d c_bar / d depth on
    0 < depth <= max_depth (depth = a/D)."""

    name: str
    compliance: object
    derivative: object
    max_depth: float
    source: str
    limit: str = ""  # why the law stops at max_depth (for the error message)


PAPADOPOULOS_DIMAROGONAS = CrackLaw(
    "papadopoulos-dimarogonas",
    _pd_compliance,
    _pd_derivative,
    0.5,
    "Papadopoulos & Dimarogonas, J. Sound Vib. 117 (1987); paper App. A",
    "the compliance integral diverges there (the crack front passes the centre; docs/derivation.md)",
)

LAWS: dict[str, CrackLaw] = {PAPADOPOULOS_DIMAROGONAS.name: PAPADOPOULOS_DIMAROGONAS}
DEFAULT_LAW = PAPADOPOULOS_DIMAROGONAS.name
MAX_DEPTH = PAPADOPOULOS_DIMAROGONAS.max_depth


def law_of(rotor, law: str | None = None) -> CrackLaw:
    """The compliance law an analysis that places its own crack on `rotor` uses: `law` when
    given, else the law of the rotor's cracks (they must agree), else DEFAULT_LAW."""
    from symrotor.errors import InputError

    if law is not None:
        if law not in LAWS:
            raise InputError("law", str(law), f"unknown compliance law; expected one of {', '.join(LAWS)}")
        return LAWS[law]
    names = sorted({c.compliance for c in getattr(rotor, "crack", ())})
    if len(names) > 1:
        raise InputError(
            getattr(rotor, "source", "rotor"), "crack.compliance", f"the cracks use different laws ({', '.join(names)})"
        )
    return LAWS[names[0]] if names else LAWS[DEFAULT_LAW]


def dimensionless_compliance(depth: float, law: str = DEFAULT_LAW) -> float:
    """c_bar = c E R^3 / (1 - nu^2) for crack depth a/D = depth (ValueError outside the law's range)."""
    return LAWS[law].compliance(float(depth))


def dimensionless_compliance_derivative(depth: float, law: str = DEFAULT_LAW) -> float:
    """d c_bar / d(a/D) at depth."""
    return LAWS[law].derivative(float(depth))


def crack_compliance(depth: float, diameter: float, E: float, nu: float, law: str = DEFAULT_LAW) -> float:
    """c [1/(N m)]: slope jump per unit bending moment, for depth a/D, diameter D [m], E [Pa]."""
    R = diameter / 2.0
    return dimensionless_compliance(depth, law) * (1.0 - nu * nu) / (E * R**3)
