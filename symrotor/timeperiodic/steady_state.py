"""Periodic steady states of the rotor under its weight and unbalance, with their stability.

At a constant spin speed W every coefficient and load has the period T = 2 pi / W (turning
cracks, breathing with the angle, eccentricity, unbalance; the weight is constant), so the
steady state is the periodic solution x(t + T) = x(t). Over one period, m Gauss-Legendre steps
of the linear system map x(0) affinely: x(T) = Phi x(0) + g, where Phi is the monodromy matrix
(`floquet`). The periodic solution starts at x0 = (I - Phi)^-1 g, exactly (shooting, one
sweep), and the Floquet multipliers (eigenvalues of Phi) say whether it is stable.

Breathing that follows the response (`switch`, `moment`) makes the system nonlinear: then the
open fractions along the orbit are fixed from the previous iterate, the affine map is built
for them and x0 solved again, until the orbit repeats (a Picard iteration on the breathing
pattern; `converged` and `residual` are reported per speed, never silently). The multipliers
are then those of the system with the converged pattern frozen.

With a response-driven law the breathing is taken at each step's start, so the orbit is first
order in the step (3e-4 between 128 and 256 steps per period on the moment law); the steps are
capped at MAX_STEPS_RESPONSE_DRIVEN there.

The orders (1X, 2X, ...) are the discrete Fourier coefficients of the orbit sampled at the m
step points of one period: exact for the orders below m / 2. m doubles until the largest order
amplitude changes by less than `tol`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from symrotor.analysis.static import torsion_held
from symrotor.assembly import assemble_system, dof_index
from symrotor.checks import POSITIVE_SPEEDS, Quantity, validated
from symrotor.model import InputError, Rotor
from symrotor.results import Plottable, Result
from symrotor.threads import limited_blas
from symrotor.timeperiodic.floquet import STABLE_MARGIN, growth, say_floquet_unstable, state_step, step_maps
from symrotor.transient.forcing import Forcing, build_forcing
from symrotor.transient.varying_system import TimeVarying, time_varying

MAPS_BYTES = 256 * 1024**2  # step maps kept to trace the orbit (else it is stepped again)
MAX_PICARD = 40
MAX_STEPS = 2048
MAX_STEPS_RESPONSE_DRIVEN = 256  # the breathing is taken at each step's start (first order in h):
# measured 3e-4 between 128 and 256 steps on the moment law, where each doubling costs its
# Picard iterations again


def affine_period(tv: TimeVarying, forcing: Forcing, steps: int, orbit: np.ndarray | None = None):
    """(Phi, g, maps): x(T) = Phi x(0) + g over one period by `steps` Gauss-Legendre steps, and
    each step's map (S, s), x+ = S x + s, to trace the orbit without solving again; the
    response-driven breathing is evaluated on `orbit` (displacements at the step starts,
    (steps, n)) when given."""
    n = len(tv.C)
    h = 2 * np.pi / abs(tv.speed) / steps
    Phi, g = np.eye(2 * n), np.zeros(2 * n)
    keep = steps * (2 * n) ** 2 * 8 <= MAPS_BYTES
    maps = []
    for S, s in step_maps(tv, steps, h, orbit, forcing):
        Phi, g = S @ Phi, S @ g + s
        if keep:
            maps.append((S, s))
    return Phi, g, maps if keep else None


def _traced(maps: list, x0: np.ndarray) -> np.ndarray:
    """States (steps + 1, 2n) at the step starts from x0 through the step maps."""
    out = np.empty((len(maps) + 1, len(x0)))
    out[0] = x = x0
    for j, (S, s) in enumerate(maps):
        out[j + 1] = x = S @ x + s
    return out


def free_force(tv: TimeVarying, forcing: Forcing):
    free = tv.system.free
    return lambda t: forcing.at(np.array([t]))[0][free]


def _orbit(tv: TimeVarying, forcing: Forcing, x0: np.ndarray, steps: int, orbit: np.ndarray | None) -> np.ndarray:
    """States (steps + 1, 2n) at the step starts of one period from x0 (the steps of
    affine_period; breathing on `orbit`, or on the states themselves when None)."""
    n = len(tv.C)
    h = 2 * np.pi / abs(tv.speed) / steps
    force = free_force(tv, forcing)
    out = np.empty((steps + 1, 2 * n))
    out[0] = x = x0
    for j in range(steps):
        x = state_step(tv, j * h, h, x, x[:n] if orbit is None else orbit[j], force)
        out[j + 1] = x
    return out


@dataclass(frozen=True, repr=False)
class PeriodicState(Result):
    speed: float  # rad/s
    orbit: np.ndarray  # (steps, n_free) displacements at the step starts of one period
    free: np.ndarray
    n_nodes: int
    multipliers: np.ndarray | None  # None: not computed (stability=False)
    steps: int
    converged: bool
    residual: float  # |x(T) - x(0)| / |x(0)| of the returned orbit

    def harmonic(self, node: int, dof: str, order: int) -> complex:
        """Complex amplitude A e^{i phase} of order k at (node, dof): x ~ A cos(k W t + phase)."""
        i = dof_index(node, dof)
        k = int(np.searchsorted(self.free, i))
        if k >= len(self.free) or self.free[k] != i:
            return 0j
        c = np.fft.rfft(self.orbit[:, k]) / len(self.orbit)
        return 2 * c[order] if order > 0 else c[0]

    @property
    def max_multiplier(self) -> float | None:
        return None if self.multipliers is None else float(np.abs(self.multipliers).max())

    @property
    def stable(self) -> bool | None:
        return None if self.multipliers is None else bool(self.max_multiplier <= 1 + STABLE_MARGIN)


def periodic_state(rotor: Rotor, speed: float, tol: float = 1e-5, steps: int = 64, n_orders: int = 3) -> PeriodicState:
    """The periodic steady state at `speed` [rad/s] (> 0) under the rotor's weight and unbalance;
    the steps per period double until the orders 1..n_orders (every DOF) change by at most
    `tol` relative to the largest."""
    tv, system, forcing = periodic_system(rotor, speed)
    n = len(system.free)
    prev = None
    while True:
        state = _solve(tv, forcing, steps, n, system.n_nodes)
        z = np.fft.rfft(state.orbit, axis=0)[1 : n_orders + 1] / len(state.orbit)
        cap = MAX_STEPS_RESPONSE_DRIVEN if tv.state_dependent else MAX_STEPS
        mean = np.abs(state.orbit.mean(axis=0)).max()
        scale = max(np.abs(z).max(), 1e-9 * mean, 1e-300)  # no orders at all (a system that does not vary): round-off
        if prev is not None and np.abs(z - prev).max() <= tol * scale or steps >= cap:
            return state
        prev, steps = z, 2 * steps


def periodic_system(rotor: Rotor, speed: float) -> tuple[TimeVarying, object, Forcing]:
    """(time-varying system, assembled system, weight and unbalance) at `speed` [rad/s] > 0."""
    if not (np.isfinite(speed) and speed > 0):
        raise InputError("speeds", f"{speed:g}", "periodic steady states need spin speeds > 0")
    r = _at_speed(rotor, speed)
    system = assemble_system(r)
    return time_varying(r, speed), system, build_forcing(system, [], r)


def _at_speed(rotor: Rotor, speed: float) -> Rotor:
    from dataclasses import replace

    return replace(rotor, speed=float(speed))


def _solve(tv: TimeVarying, forcing: Forcing, steps: int, n: int, n_nodes: int) -> PeriodicState:
    orbit_e = None
    converged, residual = True, 0.0
    for _ in range(MAX_PICARD if tv.state_dependent else 1):
        Phi, g, maps = affine_period(tv, forcing, steps, orbit_e)
        x0 = np.linalg.solve(np.eye(2 * n) - Phi, g)
        # the same steps as the map: traced through the kept maps, or solved again when they did not fit
        states = _traced(maps, x0) if maps is not None else _orbit(tv, forcing, x0, steps, orbit_e)
        if not tv.state_dependent:
            break
        new = states[:-1, :n]
        change = np.linalg.norm(new - orbit_e) / max(np.linalg.norm(new), 1e-300) if orbit_e is not None else np.inf
        orbit_e = new
        if change <= 1e-10:
            break
    else:
        converged = False
    if tv.state_dependent:  # the orbit from the converged pattern, breathing on its own response
        states = _orbit(tv, forcing, x0, steps, None)
    residual = float(np.linalg.norm(states[-1] - states[0]) / max(np.linalg.norm(states[0]), 1e-300))
    converged = converged and residual <= 1e-6
    return PeriodicState(
        float(tv.speed), states[:-1, :n], tv.system.free, n_nodes, np.linalg.eigvals(Phi), steps, converged, residual
    )


@dataclass(frozen=True, repr=False)
class PeriodicSweep(Plottable):
    speeds: np.ndarray
    states: list[PeriodicState]
    node: int
    n_orders: int

    def as_dict(self) -> dict:
        orders = []
        for k in range(1, self.n_orders + 1):
            for dof in ("v", "w"):
                z = np.array([s.harmonic(self.node, dof, k) for s in self.states])
                orders.append(
                    {
                        "order": k,
                        "node": self.node,
                        "dof": dof,
                        "amplitude": np.abs(z).tolist(),
                        "phase_deg": np.degrees(np.angle(z)).tolist(),
                    }
                )
        return {
            "speed": self.speeds.tolist(),
            "orders": orders,
            "stable": [s.stable for s in self.states],
            "max_floquet_multiplier": [s.max_multiplier for s in self.states],
            "converged": [s.converged for s in self.states],
            "residual": [s.residual for s in self.states],
            "unstable": self.unstable,
        }

    @property
    def unstable(self) -> list[dict]:
        """[{"speed", "max_floquet_multiplier", "growth_rate" [1/s]}] of the steady states that
        are unstable (a perturbation grows: the state is not what the rotor settles to)."""
        return [
            growth(s.speed, s.max_multiplier)
            for s in self.states
            if s.max_multiplier is not None and np.isfinite(s.max_multiplier) and not s.stable
        ]

    def amplitude(self, order: int, dof: str = "v") -> np.ndarray:
        return np.abs([s.harmonic(self.node, dof, order) for s in self.states])

    def rows(self) -> list[dict]:
        return [
            {
                "speed": float(s.speed),
                "order": k,
                "dof": d,
                "amplitude": float(abs(s.harmonic(self.node, d, k))),
                "phase_deg": float(np.degrees(np.angle(s.harmonic(self.node, d, k)))),
                "stable": s.stable,
            }
            for s in self.states
            for k in range(1, self.n_orders + 1)
            for d in ("v", "w")
        ]

    def _summary(self) -> str:
        return f"{len(self.speeds)} speeds {self.speeds[0]:g}..{self.speeds[-1]:g} rad/s, orders 1..{self.n_orders} at node {self.node}"

    def figure(self, title: str = "Periodic steady state"):
        from symrotor.plots import periodic_figure

        return periodic_figure(self, title)


MAX_HARMONICS = 16  # beyond, the dense Jacobian (n (2H + 1))^2 costs more than shooting


def balanced_state(
    rotor: Rotor,
    speed: float,
    n_orders: int = 3,
    tol: float = 1e-6,
    X0: np.ndarray | None = None,
    stability: bool = True,
) -> tuple[PeriodicState, np.ndarray]:
    """The periodic steady state at `speed` [rad/s] by harmonic balance (`harmonic_balance`):
    the harmonics double from max(2 n_orders, 6) until the orders 1..n_orders (every DOF)
    change by at most `tol` relative to the largest; the Floquet multipliers of the system
    with the orbit's breathing pattern frozen (`stability`; skipped when False, the larger part
    of the work). Returns the state and the coefficients (for continuation: pass them as X0 at
    the next speed)."""
    from symrotor.timeperiodic.harmonic_balance import balance

    tv, system, forcing = periodic_system(rotor, speed)
    force = free_force(tv, forcing)
    H, prev, sol = max(2 * n_orders, 6), None, None
    while True:
        start = None if X0 is None else _resized(X0, H)
        sol = balance(tv, force, H, start)
        if not sol.converged and start is not None:  # the previous speed's orbit led astray: from rest
            sol = balance(tv, force, H)
        z = np.stack([sol.order(k) for k in range(1, n_orders + 1)])
        scale = max(np.abs(z).max(), 1e-300)
        if (prev is not None and np.abs(z - prev).max() <= tol * scale) or 2 * H > MAX_HARMONICS:
            break
        prev, H, X0 = z, 2 * H, sol.X
    multipliers = None
    if stability:
        steps = max(64, 8 * n_orders)
        orbit_e = sol.orbit(steps) if tv.state_dependent else None
        multipliers = np.linalg.eigvals(affine_period(tv, forcing, steps, orbit_e)[0])
    samples = sol.orbit(4 * (2 * sol.harmonics + 1))
    state = PeriodicState(
        float(speed),
        samples,
        system.free,
        system.n_nodes,
        multipliers,
        len(samples),
        sol.converged,
        sol.residual,
    )
    return state, sol.X


def _resized(X: np.ndarray, H: int) -> np.ndarray:
    """Coefficients X with H harmonics (truncated, or padded with zeros)."""
    out = np.zeros((X.shape[0], 2 * H + 1))
    k = min(X.shape[1], 2 * H + 1)
    out[:, :k] = X[:, :k]
    return out


@limited_blas
@validated(speeds=POSITIVE_SPEEDS, method=Quantity("choice", options=("hb", "shooting")))
def periodic(
    rotor: Rotor,
    speeds: np.ndarray,
    node: int,
    n_orders: int = 3,
    progress: bool = False,
    method: str = "hb",
    stability: bool = True,
) -> PeriodicSweep:
    """Periodic steady states over `speeds` [rad/s], orders 1..n_orders at `node`; `method`
    "hb" (harmonic balance with continuation over the speeds) or "shooting"; `stability`:
    the Floquet multipliers of each state (hb only: shooting has them for free).

    Examples
    --------
    >>> import symrotor
    >>> from symrotor.paths import example
    >>> from dataclasses import replace
    >>> from symrotor.model import Crack
    >>> rotor = symrotor.load_rotor(example("ex52_ss_cracked.toml"))
    >>> turning = Crack(0.3, 0.5, frame="rotating", breathing="cosine")
    >>> rotor = replace(rotor, gravity=(-9.81, 0.0)).with_cracks((turning,))
    >>> sweep = symrotor.periodic(rotor, [890.0], 3)  # half the first critical speed
    >>> [f"{sweep.amplitude(k)[0]:.2e}" for k in (1, 2)]  # the weight's 2X exceeds the 1X there
    ['3.60e-07', '5.40e-07']
    """
    from tqdm import tqdm

    speeds = np.asarray(speeds, dtype=float)
    rotor = torsion_held(rotor, "periodic steady state")
    driven = any(d.unbalance for d in rotor.disk) or any(rotor.gravity) or rotor.complete_eccentricity
    if not driven:
        raise InputError(
            rotor.source,
            "",
            "nothing drives a steady state (no disk unbalance, no gravity, no eccentricity with its complete terms): "
            "its periodic response is zero; for the stability of the free motion use `symrotor stability`",
        )
    states, X = [], None
    for w in tqdm(speeds, desc="periodic", unit="speed", disable=not progress, leave=False):
        if method == "hb":
            st, X = balanced_state(rotor, float(w), n_orders, X0=X, stability=stability)
        else:
            st = periodic_state(rotor, float(w), steps=max(64, 8 * n_orders), n_orders=n_orders)
        states.append(st)
    sweep = PeriodicSweep(speeds, states, node, n_orders)
    say_floquet_unstable(rotor.source, sweep.unstable, "periodic steady states (an unstable one is not reached)")
    return sweep
