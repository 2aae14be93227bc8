"""Critical speeds: spin speeds where a lateral whirl frequency equals S x spin (S = 1: unbalance).

The Campbell branches are sampled over [0, max_speed]; each sign change of f_k(Omega) - S Omega
is refined by Brent's method on the damped frequency of the mode nearest the branch (torsional
modes are left out: they do not whirl). The undamped critical speed map repeats this with the
bearings replaced by isotropic springs of stiffness k, damping off.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

from symrotor.analysis.campbell import campbell
from symrotor.analysis.modal import modal
from symrotor.checks import validated
from symrotor.model import InputError, Rotor
from symrotor.results import Result
from symrotor.threads import limited_blas


@dataclass(frozen=True)
class CriticalSpeed(Result):
    speed: float  # rad/s
    whirl: str
    mode: int  # Campbell branch, lowest first
    frequency: float  # rad/s, = slope x speed

    def as_dict(self) -> dict:
        return {"speed": self.speed, "whirl": self.whirl, "mode": self.mode}


def _branch_frequency(rotor: Rotor, speed: float, near: float, whirl: str, n_modes: int) -> float:
    """Damped frequency, at `speed`, of the lateral mode of the given whirl nearest `near`."""
    every = modal(rotor, speed, n_modes).modes
    modes = [m for m in every if m.whirl == whirl] or every
    return min((m.frequency for m in modes), key=lambda f: abs(f - near))


@limited_blas
@validated
def critical_speeds(
    rotor: Rotor, slope: float = 1.0, max_speed: float | None = None, n_modes: int = 8, samples: int = 41
) -> list[CriticalSpeed]:
    """Forward and backward critical speeds: spin speeds where a lateral whirl frequency
    equals `slope` x the spin speed.

    Parameters
    ----------
    rotor : Rotor
        The rotor-bearing system.
    slope : float
        Excitation order S (1: unbalance; 2: a breathing crack's 2X), in (0, 100].
    max_speed : float, optional
        Highest spin speed searched [rad/s] (default: twice the rotor file's speed).
    n_modes : int
        Campbell branches searched.
    samples : int
        Speeds sampled before each crossing is refined by Brent's method.

    Returns
    -------
    list of CriticalSpeed
        Each with `speed` [rad/s], `whirl` ("forward" or "backward") and Campbell branch
        `mode`, sorted by speed.
    """
    if not 0 < slope <= 100:
        raise InputError("slope", f"{slope:g}", "must be in (0, 100]")
    top = 2 * abs(rotor.speed) if max_speed is None else float(max_speed)
    if not top > 0:
        raise InputError("max_speed", f"{top:g}", "must be > 0 (the rotor file's speed is 0: give --max-speed)")
    speeds = np.linspace(0.0, top, samples)
    cb = campbell(rotor, speeds, n_modes=n_modes)
    out = []
    for j in range(cb.frequencies.shape[1]):
        whirls = [w[j] for w in cb.whirl]
        g = cb.frequencies[:, j] - slope * speeds
        for k in range(len(speeds) - 1):
            wk = whirls[k] if whirls[k] in ("forward", "backward") else whirls[k + 1]
            if wk not in ("forward", "backward") or g[k] * g[k + 1] > 0 or g[k] == g[k + 1]:
                continue

            def h(s: float, j=j, k=k, wk=wk) -> float:
                near = np.interp(s, speeds[k : k + 2], cb.frequencies[k : k + 2, j])
                return _branch_frequency(rotor, s, near, wk, n_modes) - slope * s

            a, b = speeds[k], speeds[k + 1]
            ha, hb = h(a), h(b)
            s = (
                brentq(h, a, b, xtol=1e-10 * max(top, 1.0), rtol=1e-12)
                if ha * hb < 0
                else a - g[k] * (b - a) / (g[k + 1] - g[k])
            )
            out.append(CriticalSpeed(float(s), wk, j + 1, float(slope * s)))
    return sorted(out, key=lambda c: c.speed)


def isotropic_bearings(rotor: Rotor, k: float) -> Rotor:
    """The rotor with every bearing replaced by an undamped isotropic spring k [N/m]."""
    bearings = tuple(
        replace(b, kyy=k, kzz=k, kyz=0.0, kzy=0.0, cyy=0.0, czz=0.0, cyz=0.0, czy=0.0, speeds=()) for b in rotor.bearing
    )
    return replace(rotor, bearing=bearings)


@limited_blas
def critical_speed_map(rotor: Rotor, stiffness: np.ndarray, max_speed: float, n_modes: int = 8) -> dict:
    """Undamped forward critical speeds (slope 1) against isotropic bearing stiffness [N/m]:
    {"stiffness": [...], "critical_speeds": [[speeds of each stiffness]]}."""
    if not rotor.bearing:
        raise InputError(rotor.source, "bearing", "the critical speed map varies the bearings: the rotor has none")
    rows = []
    for k in stiffness:
        cs = critical_speeds(isotropic_bearings(rotor, float(k)), 1.0, max_speed, n_modes, samples=31)
        rows.append([c.speed for c in cs if c.whirl == "forward"])
    return {"stiffness": [float(k) for k in stiffness], "critical_speeds": rows}
