"""Instability is always said: the unstable modes an analysis met, as a list every result
carries (`unstable`: [{"speed", "mode", "damping_ratio"}], empty when stable) and one warning.

A mode is unstable when its damping ratio is below -DAMPING_TOL: its amplitude grows as
exp(-zeta w t). The tolerance keeps an undamped mode (zeta = 0 up to rounding, ~1e-12) stable.
"""

from __future__ import annotations

from collections.abc import Iterable

from symrotor.analysis.notices import notice

DAMPING_TOL = 1e-9


def unstable_entries(
    speed: float, damping_ratios: Iterable[float], frequencies: Iterable[float] | None = None
) -> list[dict]:
    """[{"speed", "mode", "damping_ratio", "frequency"}] for the modes (numbered from 1, as
    reported) whose damping ratio is below -DAMPING_TOL at `speed` [rad/s]."""
    freqs = list(frequencies) if frequencies is not None else None
    return [
        {"speed": float(speed), "mode": k, "damping_ratio": float(z)}
        | ({} if freqs is None else {"frequency": float(freqs[k - 1])})
        for k, z in enumerate(damping_ratios, 1)
        if z < -DAMPING_TOL
    ]


def summary(unstable: list[dict]) -> str:
    """One line: the least stable entry and how many speeds are unstable."""
    worst = min(unstable, key=lambda u: u["damping_ratio"])
    speeds = sorted({u["speed"] for u in unstable})
    at = (
        f"at {speeds[0]:g} rad/s"
        if len(speeds) == 1
        else f"at {len(speeds)} speeds from {speeds[0]:g} to {speeds[-1]:g} rad/s"
    )
    freq = f" ({worst['frequency']:.6g} rad/s)" if "frequency" in worst else ""
    return (
        f"unstable {at}: mode {worst['mode']}{freq} has damping ratio {worst['damping_ratio']:.4g} "
        f"at {worst['speed']:g} rad/s, and its response grows"
    )


def say_unstable(source: str, unstable: list[dict], what: str) -> None:
    """Warn once that `what` met unstable modes (nothing when the list is empty)."""
    if unstable:
        notice(f"{source}: {what}: {summary(unstable)}")
