"""The crack state of a time-invariant analysis of a rotor whose crack breathes or turns.

A crack that turns with the shaft (`frame = "rotating"`) or breathes (`model` other than
`open`) makes the rotor a periodic system: modal, Campbell, unbalance, FRF, critical-speed and
static analyses, which solve a time-invariant one, must freeze it. They say which state they
froze (`crack_state` in the result and its JSON, a warning on stderr) and point to the periodic
analyses (`symrotor periodic`, `symrotor stability`):

  open    every crack open at its angle at t = 0: the paper's model (the default);
  closed  every periodic crack closed, the shaft as if it were not cracked there;
  mean    the average over one revolution: a crack that turns contributes its mass, gyroscopic
          and stiffness changes averaged over its angle (the constant term of their exact
          angle series, sampled at five angles), and its stiffness change weighted by the
          breathing law's mean open fraction: 1 open, 1/2 cosine (exact: the mean of
          (1 + cos theta) / 2 over a turn), 1/2 for the response-driven laws (switch, moment:
          open half a turn under a dominant static bending, the weight's), and (1 + cos theta0)
          / 2 for a cosine crack that does not turn (it never changes).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from symrotor.analysis.notices import notice
from symrotor.assembly import System, assemble_system
from symrotor.errors import InputError
from symrotor.laws import breathing
from symrotor.model import Crack, Rotor

CRACK_STATES = ("open", "closed", "mean")
DEFAULT_STATE = "open"
MEAN_ANGLES = 5  # the angle series has harmonics 0, 2 theta and 4 theta: 5 samples over pi average it exactly


def is_periodic(crack: Crack) -> bool:
    """True when the crack makes the system time-periodic (it turns, or it breathes)."""
    return crack.frame == "rotating" or breathing.law(crack.breathing).time_varying


def periodic_cracks(rotor: Rotor) -> list[int]:
    """Indices of the rotor's cracks that turn or breathe."""
    return [i for i, c in enumerate(rotor.crack) if is_periodic(c)]


def state_of(rotor: Rotor, crack_state: str | None) -> str | None:
    """The crack state a time-invariant analysis of `rotor` uses: None when no crack is
    periodic (nothing is frozen), else `crack_state` (default open), checked."""
    if crack_state is not None and crack_state not in CRACK_STATES:
        raise InputError("crack_state", str(crack_state), f"expected one of {', '.join(CRACK_STATES)}")
    if not periodic_cracks(rotor):
        return None
    return crack_state or DEFAULT_STATE


def mean_open_fraction(crack: Crack) -> float:
    """The breathing law's open fraction averaged over one revolution (module docstring)."""
    law = breathing.law(crack.breathing)
    if not law.time_varying:
        return 1.0
    if law.driver == "angle" and crack.frame != "rotating":
        theta = np.deg2rad(crack.angle)
        return float(law.fraction(np.array(theta), np.array(0.0), np.array(0.0)))
    return 0.5


def frozen_rotor(rotor: Rotor, state: str | None) -> Rotor:
    """The rotor whose assembly is the frozen system for "open" and "closed"."""
    if state == "closed":
        keep = set(periodic_cracks(rotor))
        return rotor.with_cracks(tuple(c for i, c in enumerate(rotor.crack) if i not in keep))
    return rotor


def frozen_system(rotor: Rotor, state: str | None) -> System:
    """The assembled time-invariant system of `rotor` with its periodic cracks in `state`
    (see `state_of`)."""
    if state != "mean":
        return assemble_system(frozen_rotor(rotor, state))
    base_rotor = frozen_rotor(rotor, "closed")
    base = assemble_system(base_rotor)
    dM, dG, dK, dGst = (0 * base.M, 0 * base.G, 0 * base.K, 0 * base.Gst)
    for i in periodic_cracks(rotor):
        crack = rotor.crack[i]
        turns = crack.frame == "rotating"
        offsets = np.arange(MEAN_ANGLES) * 180.0 / MEAN_ANGLES if turns else np.zeros(1)
        samples = [
            assemble_system(base_rotor.with_cracks(base_rotor.crack + (replace(crack, angle=crack.angle + a),)))
            for a in offsets
        ]
        mean = {k: _mean(samples, k) for k in ("M", "G", "Gst", "K")}
        dM = dM + mean["M"] - base.M
        dG = dG + mean["G"] - base.G
        dGst = dGst + mean["Gst"] - base.Gst
        dK = dK + mean_open_fraction(crack) * (mean["K"] - base.K)
    out = replace(
        base,
        M=(base.M + dM).tocsr(),
        G=(base.G + dG).tocsr(),
        K=(base.K + dK).tocsr(),
        Gst=(base.Gst + dGst).tocsr(),
        K_base=None if base.K_base is None else (base.K_base + dK).tocsr(),
    )
    return out


def _mean(systems: list[System], name: str):
    return sum(getattr(s, name) for s in systems[1:]) / len(systems) + getattr(systems[0], name) / len(systems)


def frozen_state(rotor: Rotor, crack_state: str | None, what: str) -> str | None:
    """The state of `state_of`; when the user did not choose it, a warning says that the
    time-invariant `what` froze the periodic cracks in it (the result says it either way)."""
    state = state_of(rotor, crack_state)
    if state is not None and crack_state is None:
        say_frozen(rotor, state, what)
    return state


def say_frozen(rotor: Rotor, state: str, what: str) -> None:
    """Warn that a time-invariant `what` froze the periodic cracks in `state`."""
    cracks = periodic_cracks(rotor)
    kinds = sorted(
        {
            ("turns with the shaft" if rotor.crack[i].frame == "rotating" else "")
            + (" and " if rotor.crack[i].frame == "rotating" and is_breathing(rotor.crack[i]) else "")
            + (f"breathes ({rotor.crack[i].breathing})" if is_breathing(rotor.crack[i]) else "")
            for i in cracks
        }
    )
    which = "crack " + ", ".join(str(i + 1) for i in cracks)
    notice(
        f"{rotor.source}: {which} {' / '.join(kinds)}: the rotor is a periodic system; this {what} "
        f"freezes it with the crack {state} (crack_state, --crack-state open|closed|mean); "
        "`symrotor periodic` and `symrotor stability` analyse it as periodic"
    )


def is_breathing(crack: Crack) -> bool:
    return breathing.law(crack.breathing).time_varying
