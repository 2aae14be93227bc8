"""Loads: step, impulse, harmonic, unbalance — as a constant part, harmonic parts and an
initial velocity, so that each solver can treat them exactly.

    Q(t) = Q0 + sum_j Re(Qhat_j e^{i w_j t}),   e'(0) = M^-1 P   (impulses P [N s])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from symrotor.assembly import System, gravity_load, loaded_index, rotating_load
from symrotor.model import InputError, Rotor
from symrotor.model.schema import node_dof
from symrotor.transient.speed import SpeedProfile

KINDS = ("step", "impulse", "harmonic")


@dataclass(frozen=True)
class Load:
    """kind at (node, dof): step [N], impulse [N s], harmonic amp sin(freq t) [N, rad/s]."""

    kind: str
    node: int
    dof: str
    amplitude: float
    frequency: float = 0.0

    def __post_init__(self) -> None:
        from symrotor.checks import choice, dof_of, integer, number

        what = f"Load({self.kind!r}, {self.node!r}, {self.dof!r}, ...)"
        choice(self.kind, "loads", KINDS)
        integer(self.node, "loads", what, lo=1)
        dof_of(self.dof, "loads", what)
        number(self.amplitude, "loads", what, bound="force")
        number(self.frequency, "loads", what, lo=0.0, bound="speed")

    def label(self) -> str:
        tail = f":{self.frequency:g}" if self.kind == "harmonic" else ""
        return f"{self.kind}:{self.node}:{self.dof}:{self.amplitude:g}{tail}"


def parse_load(text: str, rotor: Rotor, option: str = "--force") -> Load:
    """step|impulse|harmonic:NODE:DOF:AMP[:FREQ]; FREQ [rad/s] defaults to the rotor speed."""
    parts = text.split(":")
    if len(parts) < 4 or parts[0] not in KINDS:
        raise InputError(option, text, "expected step|impulse|harmonic:NODE:DOF:AMP[:FREQ], e.g. step:4:v:1")
    kind = parts[0]
    if len(parts) > (5 if kind == "harmonic" else 4):
        raise InputError(option, text, f"too many fields for a {kind} load")
    node, _ = node_dof(parts[1], parts[2], rotor, option, text)
    try:
        amp = float(parts[3])
        freq = float(parts[4]) if len(parts) == 5 else rotor.speed
    except ValueError:
        raise InputError(option, text, "AMP and FREQ must be numbers") from None
    if not (np.isfinite(amp) and np.isfinite(freq)):
        raise InputError(option, text, "AMP and FREQ must be finite")
    return Load(kind, node, parts[2], amp, freq if kind == "harmonic" else 0.0)


@dataclass(frozen=True)
class Forcing:
    """All-DOF vectors: constant q0, harmonics [(Qhat complex, w)], impulse p [N s], and the
    displacement at t = 0 (zero: from rest; or the static deflection under q0)."""

    constant: np.ndarray
    harmonics: list[tuple[np.ndarray, float]]
    impulse: np.ndarray
    initial_displacement: np.ndarray | None = None
    # at a varying speed: the rotating load (f_c, f_s) [kg m per DOF] of `assembly.rotating_load`
    rotating: tuple[np.ndarray, np.ndarray] | None = None
    profile: SpeedProfile | None = None

    def at(self, t: np.ndarray) -> np.ndarray:
        """Q(t) for times t: (len(t), ndof)."""
        t = np.atleast_1d(t)
        out = np.broadcast_to(self.constant, (len(t), len(self.constant))).copy()
        for qh, w in self.harmonics:
            out += np.real(np.exp(1j * w * t)[:, None] * qh[None, :])
        if self.rotating is not None:
            # the unbalance follows the shaft angle th(t): centrifugal W^2 and tangential a = W' parts
            W2, a, turn = self.profile.speed(t) ** 2, self.profile.alpha, self.profile.angle(t)
            c, s = np.cos(turn), np.sin(turn)
            f_c, f_s = self.rotating
            out += np.outer(W2 * c + a * s, f_c) + np.outer(W2 * s - a * c, f_s)
        return out

    @property
    def max_frequency(self) -> float:
        top = self.profile.top if self.rotating is not None else 0.0
        return max([w for _, w in self.harmonics] + [top], default=0.0)


STARTS = ("rest", "static")


def build_forcing(
    system: System, loads: list[Load], rotor: Rotor, start: str = "rest", profile: SpeedProfile | None = None
) -> Forcing:
    """Loads of the command line plus the rotor's weight (`gravity`) and the disks' unbalance
    (a force rotating at the speed). `start`: "rest" (zero displacement and velocity at t = 0)
    or "static" (at rest in the static deflection under the constant loads and the weight, as a
    rotor sagging in its bearings before it is excited). With a varying speed `profile` the
    unbalance follows the shaft's angle, with its tangential part."""
    if start not in STARTS:
        raise InputError("start", start, f"expected one of {', '.join(STARTS)}")
    n = system.ndof
    q0, p = np.zeros(n), np.zeros(n)
    if any(rotor.gravity):
        q0 += gravity_load(system, rotor.gravity)
    harm: dict[float, np.ndarray] = {}
    for ld in loads:
        i = loaded_index(system, ld.node, ld.dof, ld.label())
        if ld.kind == "step":
            q0[i] += ld.amplitude
        elif ld.kind == "impulse":
            p[i] += ld.amplitude
        else:  # amp sin(w t) = Re(-i amp e^{i w t})
            harm.setdefault(ld.frequency, np.zeros(n, complex))[i] += -1j * ld.amplitude
    W = rotor.speed if profile is None else profile.w0
    varying = profile is not None and not profile.is_constant
    f_c, f_s = rotating_load(system, rotor)
    rotating = None
    if np.any(f_c) or np.any(f_s):
        if varying:
            rotating = (f_c, f_s)
        else:  # W^2 (f_c cos W t + f_s sin W t)
            h = harm.setdefault(W, np.zeros(n, complex))
            h += W * W * (f_c - 1j * f_s)
    e0 = None
    if start == "static" and np.any(q0):
        from symrotor.analysis.static import solve_static

        e0 = solve_static(system, q0)
    return Forcing(
        q0,
        sorted(((v, w) for w, v in harm.items()), key=lambda x: x[1]),
        p,
        e0,
        rotating,
        profile if varying else None,
    )
