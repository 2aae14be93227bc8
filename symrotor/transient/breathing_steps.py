"""Gauss-Legendre steps of a rotor whose cracks breathe with the response (the `switch` and
`moment` laws), with every step's law evaluated on the motion and the switchings located.

A crack's law reads its element's curvatures kn, kt, which are linear in the coordinates:
kn = cos(theta) dy - sin(theta) dz, with dy = ry . y and dz = rz . y the rotation differences
over its element (`Breathers`). Within a step of h from t0:

  - a smooth law (`moment`) is evaluated at each stage time t0 + c_i h on the state at the
    step's start. (Predicting the stage states, y + c_i h v + (c_i h)^2 / 2 y'', feeds the
    unresolved high modes of a full model into the law, which then pumps them parametrically:
    measured unstable on ROSS's rotor_example at 16 steps per sample.)
  - a switching law (`switch`, the hinge) keeps its open or closed state over the step. When
    the curvature's sign at the step's end disagrees, the switching instant is located on the
    cubic Hermite interpolant of the step (the root of kn in the step, `_root`), the step is
    split there, and the crack switches at that instant (`located_step`), not at a sample or
    step time. The split steps are Gauss-Legendre steps like the others.

The compiled stepper (`native_steps.breathing_steps`) takes the steps and returns to Python at
each switching, which `located_step` takes; without it every step is `located_step`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from symrotor.laws.breathing import curvatures
from symrotor.progress import stepping_bar
from symrotor.transient import native_steps
from symrotor.transient.gauss_legendre import GAUSS_C, state_after
from symrotor.transient.varying_system import TimeVarying

MAX_PIECES = 16  # splits of one step at most (a crack touching zero curvature again and again)
SAME_INSTANT = 1e-12  # a root closer than this fraction of the step to its start: switched there
ROOT_TOL = 1e-13  # the switching instant, as a fraction of the step


@dataclass(frozen=True)
class Breathers:
    """The cracks whose law reads the response, on the coordinates y of a system (free-DOF
    displacements e = D y): their positions in `tv.cracks`, the rows ry, rz (k, n) of their
    rotation differences, and which of them switch."""

    index: np.ndarray
    ry: np.ndarray
    rz: np.ndarray
    switching: np.ndarray

    @staticmethod
    def of(tv: TimeVarying, D: np.ndarray | None, n: int) -> Breathers:
        """The response-driven cracks of `tv`; D (n_free, n) maps the coordinates to the
        free-DOF displacements (None: the coordinates are those)."""
        index = [i for i, c in enumerate(tv.cracks) if c.law.response_driven]
        ry, rz = np.zeros((len(index), n)), np.zeros((len(index), n))
        for r, i in enumerate(index):
            rows = [np.zeros(n) if k < 0 else (np.eye(n)[k] if D is None else D[k]) for k in tv.cracks[i].dofs]
            ry[r], rz[r] = rows[1] - rows[0], rows[3] - rows[2]
        switching = np.array([tv.cracks[i].law.gradient is None for i in index], dtype=bool)
        return Breathers(np.array(index, dtype=int), ry, rz, switching)

    def curvatures(self, theta: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(kn, kt) (..., k) of each crack at its angles theta (..., k) [rad], coordinates y (..., n)."""
        q = np.stack([np.zeros_like(theta), y @ self.ry.T, np.zeros_like(theta), y @ self.rz.T], axis=-1)
        return curvatures(theta, q)

    def switch_states(self, tv: TimeVarying, t: float, y: np.ndarray) -> np.ndarray:
        """(k,) 1.0 where a crack's curvature at time t [s] opens it, else 0.0 (the switching
        cracks' state; the others' entries unused)."""
        kn, _ = self.curvatures(tv.angles(np.array([t]))[0, self.index], y)
        return (kn > 0).astype(float)


def fractions(tv: TimeVarying, br: Breathers, times: np.ndarray, y: np.ndarray, fs: np.ndarray) -> np.ndarray:
    """(T, n_cracks) open fractions at times (T,) [s]: the response-driven cracks from the
    coordinates y (T, n) there (a switching crack: its state fs), the others from their angles."""
    out = tv.angle_fractions(times)
    if len(br.index):
        th = tv.angles(times)
        kn, kt = br.curvatures(th[:, br.index], y)
        for r, i in enumerate(br.index):
            out[:, i] = fs[r] if br.switching[r] else tv.cracks[i].law.fraction(th[:, i], kn[:, r], kt[:, r])
    return out


def piece(
    tv: TimeVarying,
    force: Callable[[np.ndarray], np.ndarray],
    br: Breathers,
    t0: float,
    h: float,
    x: np.ndarray,
    fs: np.ndarray,
) -> np.ndarray:
    """One Gauss-Legendre step of h [s] from the state x = [y; y'] at t0 [s]: the state after
    it; the laws on the state at its start, the switching cracks in their states fs."""
    y = x[: len(x) // 2]
    times = t0 + np.array(GAUSS_C) * h
    M, Cs, K = tv.matrices_from(tv.weights_many(times, fractions(tv, br, times, np.stack([y, y]), fs)))
    return state_after(M, Cs, K, force(times), h, x)


def _root(tv: TimeVarying, br: Breathers, r: int, t0: float, h: float, x0: np.ndarray, x1: np.ndarray) -> float:
    """The fraction s of the step (t0, t0 + h) [s] where crack r's curvature kn changes sign,
    on the cubic Hermite interpolant of the states x0, x1 at its ends (0 when it has no sign
    change there: the crack is already past it at the start)."""
    n = len(x0) // 2
    ay, by, cy, dy = (float(br.ry[r] @ v) for v in (x0[:n], x0[n:] * h, x1[:n], x1[n:] * h))
    az, bz, cz, dz = (float(br.rz[r] @ v) for v in (x0[:n], x0[n:] * h, x1[:n], x1[n:] * h))
    i = int(br.index[r])

    def kn(s: float) -> float:
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, 3 * s**2 - 2 * s**3, s**3 - s**2
        theta = tv.angle_of(i, t0 + s * h)
        y = h00 * ay + h10 * by + h01 * cy + h11 * dy
        z = h00 * az + h10 * bz + h01 * cz + h11 * dz
        return math.cos(theta) * y - math.sin(theta) * z

    a, b = kn(0.0), kn(1.0)
    if (a > 0) == (b > 0) or a == 0.0:
        return 0.0
    return float(brentq(kn, 0.0, 1.0, xtol=ROOT_TOL, maxiter=500, full_output=True, disp=False)[0])


def located_step(
    tv: TimeVarying,
    force: Callable[[np.ndarray], np.ndarray],
    br: Breathers,
    t0: float,
    h: float,
    x: np.ndarray,
    fs: np.ndarray,
    reached: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The step (t0, t0 + h) [s] from x with its switchings located: split at the first crack
    whose curvature changes sign, which switches there, until no sign disagrees at the end
    (at most MAX_PIECES splits). (state at t0 + h, switch states). `reached`: the state the
    whole step reaches with the switch states fs, when the caller has taken it."""
    n = len(x) // 2
    fs = fs.copy()
    end = t0 + h
    for _ in range(MAX_PIECES):
        x1 = piece(tv, force, br, t0, end - t0, x, fs) if reached is None else reached
        reached = None
        wrong = np.flatnonzero(br.switching & (br.switch_states(tv, end, x1[:n]) != fs))
        if not len(wrong):
            return x1, fs
        roots = [_root(tv, br, r, t0, end - t0, x, x1) for r in wrong]
        first = int(np.argmin(roots))
        s = roots[first]
        if s * (end - t0) > SAME_INSTANT * h:
            x, t0 = piece(tv, force, br, t0, s * (end - t0), x, fs), t0 + s * (end - t0)
        fs[wrong[first]] = 1.0 - fs[wrong[first]]
    return piece(tv, force, br, t0, end - t0, x, fs), fs


def breathing_run(
    tv: TimeVarying,
    force: Callable[[np.ndarray], np.ndarray],
    grid: np.ndarray,
    x0: np.ndarray,
    m: int,
    D: np.ndarray | None = None,
) -> np.ndarray:
    """States [y, y'] (len(grid), 2n) on the uniform grid, m steps per interval, of a system
    whose cracks breathe with the response (D: coordinates to free-DOF displacements, None for
    the identity); compiled when it can be (`native_steps.breathing_steps`)."""
    n = len(x0) // 2
    br = Breathers.of(tv, D, n)
    h = float(grid[1] - grid[0]) / m
    nsteps = (len(grid) - 1) * m
    x = np.asarray(x0, dtype=float).copy()
    fs = br.switch_states(tv, float(grid[0]), x[:n])
    out = np.empty((nsteps, 2 * n))
    bar = stepping_bar(len(grid) - 1)
    if native_steps.breathing_available(tv, n):

        def switching(s: int, x: np.ndarray, fs: np.ndarray, reached: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return located_step(tv, force, br, float(grid[0]) + s * h, h, x, fs, reached)

        native_steps.breathing_steps(tv, force, br, float(grid[0]), h, x, fs, out, switching, bar, m)
    else:
        for s in range(nsteps):
            x, fs = located_step(tv, force, br, float(grid[0]) + s * h, h, x, fs)
            out[s] = x
            if (s + 1) % m == 0:
                bar.update()
    bar.close()
    return np.vstack([np.asarray(x0, dtype=float)[None, :], out[m - 1 :: m]])
