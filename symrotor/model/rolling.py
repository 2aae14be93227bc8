"""Ball and roller bearings: their radial stiffness from the rolling elements and the static load.

A rolling-element bearing's stiffness grows with its load (Hertzian contact), and is larger
along the load than across it. Friswell et al. (2010, Dynamics of Rotating Machines,
pp. 182-185) give, with n elements, the static radial load F [N] and the contact angle alpha:

    ball:    k_load = 13e6 n^(2/3) d^(1/3) F^(1/3) cos(alpha)^(5/3)    d the ball diameter [m]
    roller:  k_load = 1e9  n^0.9   l^0.8   F^0.1   cos(alpha)^1.9      l the roller length [m]

and the stiffness across the load as a ratio of it, tabulated at 8, 12 and 16 elements
(ball 0.46, 0.64, 0.73; roller 0.49, 0.66, 0.74) and taken between them on the parabola
through the three (ROSS's `BallBearingElement` and `RollerBearingElement` do the same, and
extrapolate it; here a count outside the table is refused, since the parabola turns down
beyond 18 and goes negative near 34). Rolling-element damping is light: c = damping x k, with
ROSS's default damping = 1.25e-5 s ((0.25 to 2.5) x 1e-5 is typical).

Nothing couples the two directions, so in the rotor's (Y, Z) the coefficients are
k_load u u^T + k_across v v^T, u the load's direction (gravity's, unless `direction` is given).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from symrotor.model.fluid_film import in_rotor_frame

KINDS = ("ball", "roller")
# Friswell et al. (2010): (constant, exponents of n, size, F, cos alpha) and the across/along
# ratio at 8, 12, 16 elements
LAWS = {
    "ball": (13.0e6, (2.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 5.0 / 3.0), (0.46, 0.64, 0.73)),
    "roller": (1.0e9, (0.9, 0.8, 0.1, 1.9), (0.49, 0.66, 0.74)),
}
TABULATED = (8, 12, 16)  # element counts of the ratio's table
DAMPING = 1.25e-5  # [s] c = DAMPING x k (ROSS's default)
MAX_CONTACT_ANGLE = 60.0  # [deg] beyond it a radial bearing's radial stiffness is not what this law gives


@dataclass(frozen=True)
class RollingBearing:
    """A ball or roller bearing (`kind`) of `count` elements of `size` [m] (ball diameter or
    roller length) under the static radial `load` [N], at `contact_angle` [deg]; `damping` [s]
    scales the stiffness into the damping; `direction` (Y, Z) of the load (None: gravity's)."""

    kind: str
    count: int
    size: float
    load: float
    contact_angle: float = 0.0
    damping: float = DAMPING
    direction: tuple[float, float] | None = None

    def stiffness(self) -> tuple[float, float]:
        """(along the load, across it) [N/m]."""
        k0, (a, b, c, d), table = LAWS[self.kind]
        along = k0 * self.count**a * self.size**b * self.load**c * math.cos(math.radians(self.contact_angle)) ** d
        return along, across_ratio(table, self.count) * along

    def coefficients(self, load_direction: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
        """(K [N/m], C [N s/m]) 2 x 2 in (Y, Z), the load along the unit vector `load_direction`."""
        K = in_rotor_frame(np.diag(self.stiffness()), load_direction)  # along the load, then across it
        return K, self.damping * K


def across_ratio(table: tuple[float, float, float], count: int) -> float:
    """The across/along stiffness ratio at `count` elements: the parabola through the table's
    three points (the tabulated values themselves at 8, 12 and 16)."""
    if count in TABULATED:
        return table[TABULATED.index(count)]
    out = 0.0
    for i, (xi, yi) in enumerate(zip(TABULATED, table, strict=True)):
        others = [x for j, x in enumerate(TABULATED) if j != i]
        out += yi * math.prod((count - x) / (xi - x) for x in others)
    return out
