"""Stability of the time-periodic rotor: Floquet multipliers of the monodromy matrix.

With a rotating crack (open or breathing with the angle) or mass eccentricity, the free motion
M(t) e'' + Cs(t) e' + K(t) e = 0 has coefficients of period T = 2 pi / W. Its monodromy matrix
Phi(T) maps the state x = [e; e'] at t over one period; the system is asymptotically stable
when every Floquet multiplier mu (eigenvalue of Phi(T)) lies inside the unit circle, and an
undamped stable system has |mu| = 1.

Phi(T) is the product of 2-stage Gauss-Legendre steps, each affine in x = [e; e'] (the stage
slopes of e eliminated, so each step solves a system of 2n for the stage accelerations:
`gauss_legendre.affine_steps`).
The method is A-stable and its amplification has modulus 1 on the imaginary axis, so an
undamped stable mode keeps |mu| = 1 to round-off, and the steps per period double until the
largest |mu| changes by less than MULTIPLIER_TOL. Response-driven breathing makes the system
nonlinear; it has no monodromy matrix and is refused (use `periodic`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace

import numpy as np

from symrotor.analysis.eigensolve import state_operator
from symrotor.analysis.notices import notice
from symrotor.analysis.state import pencil
from symrotor.analysis.static import torsion_held
from symrotor.checks import POSITIVE_SPEEDS, validated
from symrotor.model import InputError, Rotor
from symrotor.results import Plottable
from symrotor.threads import limited_blas
from symrotor.transient.forcing import Forcing
from symrotor.transient.gauss_legendre import GAUSS_C, affine_steps, state_after
from symrotor.transient.varying_system import TimeVarying, is_time_varying, time_varying

MULTIPLIER_TOL = 1e-7
STABLE_MARGIN = 1e-6  # |mu| <= 1 + this counts as stable (an undamped mode sits on the circle)
MAX_STEPS = 4096
# a largest multiplier above this at two resolutions is unstable even when its value has not settled
# (a strongly growing mode: |mu| = 1e26 is known to be > 1 long before it is known to 7 digits)
CLEARLY_UNSTABLE = 1.01


def _stages(
    tv: TimeVarying, t0: float, h: float, e: np.ndarray | None, force: Callable[[float], np.ndarray] | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """(M, Cs, K) (1, 2, n, n) and the loads (1, 2, n) at the two stage times of [t0, t0 + h]."""
    times = [t0 + c * h for c in GAUSS_C]
    M, Cs, K = (np.stack(x)[None] for x in zip(*(tv.matrices(x, e) for x in times), strict=True))
    F = None if force is None else np.stack([force(x) for x in times])[None]
    return M, Cs, K, F


def state_step(
    tv: TimeVarying,
    t0: float,
    h: float,
    x: np.ndarray,
    e: np.ndarray | None = None,
    force: Callable[[float], np.ndarray] | None = None,
) -> np.ndarray:
    """The state x = [e; e'] one step on (the same step as `step_maps` gives as a map, one
    right-hand side)."""
    M, Cs, K, F = _stages(tv, t0, h, e, force)
    return state_after(M[0], Cs[0], K[0], None if F is None else F[0], h, x)


def step_maps(
    tv: TimeVarying, steps: int, h: float, orbit: np.ndarray | None = None, forcing: Forcing | None = None
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Each Gauss-Legendre step's affine map (S, s), x+ = S x + s of x = [e; e'], over `steps`
    steps of h [s] from t = 0, in order, formed MONODROMY_BATCH steps at a time (the matrices
    and loads at every stage time of the batch at once); a response-driven law breathes on
    `orbit` (the displacements at the step starts); `forcing` None: free motion (s = 0)."""
    free, n = tv.system.free, len(tv.C)
    for j0 in range(0, steps, MONODROMY_BATCH):
        j = np.arange(j0, min(j0 + MONODROMY_BATCH, steps))
        times = ((j[:, None] + np.array(GAUSS_C)[None, :]) * h).ravel()
        if tv.state_dependent:  # both stages of a step breathe on the orbit at its start
            starts = np.repeat(j, len(GAUSS_C))
            fractions = np.stack(
                [tv.open_fractions(t, None if orbit is None else orbit[k]) for t, k in zip(times, starts, strict=True)]
            )
            mats = tv.matrices_from(tv.weights_many(times, fractions))
        else:
            mats = tv.matrices_many(times)
        M, Cs, K = (Y.reshape(len(j), 2, n, n) for Y in mats)
        F = None if forcing is None else forcing.at(times)[:, free].reshape(len(j), 2, n)
        yield from zip(*affine_steps(M, Cs, K, F, h), strict=True)


def monodromy(tv: TimeVarying, steps: int) -> np.ndarray:
    """Phi(T), T = 2 pi / W, from `steps` Gauss-Legendre steps over the period (`step_maps`)."""
    Phi = np.eye(2 * len(tv.C))
    for S, _ in step_maps(tv, steps, 2 * np.pi / abs(tv.speed) / steps):
        Phi = S @ Phi
    return Phi


MONODROMY_BATCH = 64


@dataclass(frozen=True)
class FloquetResult:
    speed: float  # rad/s
    multipliers: np.ndarray  # complex, every Floquet multiplier
    steps: int  # Gauss-Legendre steps per period (0: a system that does not vary, exp(lambda T) exact)
    change: float  # change of the largest |mu| at the last doubling
    settled: bool = True  # False: |mu| grew past CLEARLY_UNSTABLE at every resolution without settling

    @property
    def max_multiplier(self) -> float:
        return float(np.abs(self.multipliers).max())

    @property
    def stable(self) -> bool:
        return self.max_multiplier <= 1.0 + STABLE_MARGIN


def growth(speed: float, multiplier: float) -> dict:
    """An unstable point's entry: the speed [rad/s], the largest Floquet multiplier and its
    growth rate ln|mu| / T [1/s] over the period T = 2 pi / W."""
    return {
        "speed": float(speed),
        "max_floquet_multiplier": float(multiplier),
        "growth_rate": float(np.log(multiplier) * abs(speed) / (2 * np.pi)),
    }


def floquet(rotor: Rotor, speed: float) -> FloquetResult:
    """Floquet multipliers of the rotor's free motion at spin speed `speed` [rad/s] (> 0)."""
    if not np.isfinite(speed) or speed == 0:
        raise InputError("speeds", f"{speed:g}", "a periodic system needs a nonzero spin speed")
    tv = time_varying(rotor, speed)
    if tv.state_dependent:
        bad = next(c for c in tv.cracks if c.law.response_driven)
        raise InputError(
            rotor.source,
            "crack.model",
            f"{bad.law.name!r} breathes with the response: the system is "
            "nonlinear and has no Floquet multipliers; use 'cosine' or 'open', or symrotor periodic",
        )
    if not is_time_varying(rotor):  # constant M, C, K: the multipliers are exp(lambda T), exactly
        return FloquetResult(float(speed), invariant_multipliers(tv), 0, 0.0)
    steps, prev, last, growing, before = 32, None, None, False, None
    while steps <= MAX_STEPS:
        mu = np.linalg.eigvals(monodromy(tv, steps))
        top = float(np.abs(mu).max())
        if prev is not None and settled_error(abs(top - prev), before) <= MULTIPLIER_TOL * max(top, 1.0):
            return FloquetResult(float(speed), mu, steps, abs(top - prev))
        before = None if prev is None else abs(top - prev)
        # growing at the last two resolutions: unstable, though its value has not settled
        last = FloquetResult(float(speed), mu, steps, abs(top - prev), settled=False) if prev is not None else None
        growing = prev is not None and min(prev, top) > CLEARLY_UNSTABLE
        prev, steps = top, 2 * steps
    if growing:
        return last
    raise InputError(
        "speeds",
        f"{speed:g}",
        f"the Floquet multipliers did not settle with {MAX_STEPS} steps per period, and do not clearly grow: "
        "stability cannot be told at this speed",
    )


def invariant_multipliers(tv: TimeVarying) -> np.ndarray:
    """exp(lambda T), T = 2 pi / W, for every eigenvalue lambda of the state matrix of a system
    that does not vary (what integrating its monodromy approximates, for a dense eigensolve)."""
    M, Cs, K = (Y[0] for Y in tv.matrices_many(np.zeros(1)))
    return np.exp(np.linalg.eigvals(state_operator(*pencil(M, Cs, K))) * 2 * np.pi / abs(tv.speed))


def settled_error(change: float, previous: float | None) -> float:
    """The error of the finer of two resolutions from their `change`: change / (rho - 1) when
    the `previous` doubling's change is rho = ORDER_RATIO times larger (within a factor of two:
    the steps' order-4 regime, where each doubling divides the error by 16), else the change
    itself. Measured on Nelson-McVaugh made unstable: rho = 15.3, 15.9, 16.0 from 128 steps on,
    so the multiplier is accepted one doubling (half the work) earlier."""
    if previous is not None and change > 0 and ORDER_RATIO / 2 <= previous / change <= 2 * ORDER_RATIO:
        return change / (previous / change - 1.0)
    return change


ORDER_RATIO = 16.0  # 2^4: Gauss-Legendre 2-stage is order 4


@dataclass(frozen=True, repr=False)
class StabilityChart(Plottable):
    speeds: np.ndarray
    depths: np.ndarray | None  # crack depths a/D of the first crack (rows), or None
    max_multiplier: np.ndarray  # (n_speeds,) or (n_depths, n_speeds)

    @property
    def stable(self) -> np.ndarray:
        return self.max_multiplier <= 1.0 + STABLE_MARGIN

    @property
    def unstable(self) -> list[dict]:
        """[{"speed", "depth" (with depths), "max_floquet_multiplier", "growth_rate" [1/s]}] of
        the unstable points; growth rate ln|mu| / T, T = 2 pi / W the period."""
        mu = np.atleast_2d(self.max_multiplier)
        depths = [None] if self.depths is None else list(self.depths)
        return [
            growth(w, mu[i, j]) | ({} if d is None else {"depth": float(d)})
            for i, d in enumerate(depths)
            for j, w in enumerate(self.speeds)
            if mu[i, j] > 1.0 + STABLE_MARGIN
        ]

    def as_dict(self) -> dict:
        out = {
            "speed": self.speeds.tolist(),
            "max_floquet_multiplier": self.max_multiplier.tolist(),
            "stable": self.stable.tolist(),
            "unstable": self.unstable,
        }
        if self.depths is not None:
            out["depth"] = self.depths.tolist()
        return out

    def rows(self) -> list[dict]:
        mu = np.atleast_2d(self.max_multiplier)
        depths = [None] if self.depths is None else list(self.depths)
        return [
            {
                "speed": float(s),
                "depth": None if d is None else float(d),
                "max_floquet_multiplier": float(mu[i, j]),
                "stable": bool(mu[i, j] <= 1.0 + STABLE_MARGIN),
            }
            for i, d in enumerate(depths)
            for j, s in enumerate(self.speeds)
        ]

    def _summary(self) -> str:
        return f"{len(self.speeds)} speeds, {int(np.sum(~self.stable))} unstable points"

    def figure(self, title: str = "Stability (Floquet)"):
        from symrotor.plots import stability_figure

        return stability_figure(self, title)


@limited_blas
@validated(speeds=POSITIVE_SPEEDS)
def stability(
    rotor: Rotor, speeds: np.ndarray, depths: np.ndarray | None = None, progress: bool = False
) -> StabilityChart:
    """Largest Floquet multiplier over `speeds` [rad/s], and over the first crack's `depths`.

    Examples
    --------
    >>> import symrotor
    >>> from symrotor.model import Crack
    >>> from symrotor.paths import example
    >>> shaft = symrotor.load_rotor(example("ex52_ss_cracked.toml"))
    >>> rotor = shaft.with_cracks((Crack(0.3, 0.5, frame="rotating", breathing="cosine"),))
    >>> symrotor.stability(rotor, [890.0, 3560.0]).unstable  # undamped: no multiplier outside the unit circle
    []
    """
    from tqdm import tqdm

    speeds = np.asarray(speeds, dtype=float)
    rotor = torsion_held(rotor, "stability chart")
    if depths is not None and not rotor.crack:
        raise InputError("depths", "", "the rotor has no crack to vary")
    rotors = (
        [rotor]
        if depths is None
        else [rotor.with_cracks((replace(rotor.crack[0], depth=float(d)),) + rotor.crack[1:]) for d in depths]
    )
    bar = tqdm(total=len(rotors) * len(speeds), desc="floquet", unit="speed", disable=not progress, leave=False)
    rows = []
    for r in rotors:
        row = []
        for w in speeds:
            row.append(floquet(r, float(w)).max_multiplier)
            bar.update()
        rows.append(row)
    bar.close()
    mm = np.array(rows)
    chart = StabilityChart(
        speeds, None if depths is None else np.asarray(depths, float), mm[0] if depths is None else mm
    )
    say_floquet_unstable(rotor.source, chart.unstable, "stability chart")
    return chart


def say_floquet_unstable(source: str, unstable: list[dict], what: str) -> None:
    """One warning naming the fastest-growing unstable point."""
    if unstable:
        worst = max(unstable, key=lambda u: u["growth_rate"])
        at = f" depth {worst['depth']:g}," if "depth" in worst else ""
        notice(
            f"{source}: {what}: unstable at {len(unstable)} point(s); the fastest grows at {worst['speed']:g} rad/s,{at} "
            f"max |mu| {worst['max_floquet_multiplier']:.4g} (amplitude x e per {1 / worst['growth_rate']:.3g} s)"
        )
