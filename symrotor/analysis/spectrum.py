"""Orders and spectra of a response: the crack's signature is in its 2X and 3X components.

`orders` fits A_0 + sum_k a_k cos(k W t) + b_k sin(k W t) by least squares over the last
whole number of revolutions (so a steady periodic response is resolved exactly, and a
transient start is left out), and reports amplitude (0-peak) and phase of each order k,
x ~ A_k cos(k W t + phase_k). `spectrum` is the one-sided amplitude spectrum (Hann window,
amplitude-corrected) for everything that is not an order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from symrotor.model import InputError
from symrotor.results import Result


@dataclass(frozen=True, repr=False)
class Orders(Result):
    speed: float  # rad/s
    orders: tuple[int, ...]
    amplitude: np.ndarray  # 0-peak, per order
    phase_deg: np.ndarray
    mean: float
    revolutions: int  # whole revolutions fitted
    residual: float  # rms of what the orders leave, relative to the rms of the signal about its mean

    def as_dict(self) -> dict:
        return {"speed": self.speed, "mean": self.mean, "revolutions": self.revolutions, "residual": self.residual,
                "orders": [{"order": k, "amplitude": float(a), "phase_deg": float(p)}
                           for k, a, p in zip(self.orders, self.amplitude, self.phase_deg, strict=True)]}  # fmt: skip

    def rows(self) -> list[dict]:
        return self.as_dict()["orders"]

    def _summary(self) -> str:
        amps = ", ".join(f"{k}X {a:.3g}" for k, a in zip(self.orders, self.amplitude, strict=True))
        return f"{amps} at {self.speed:g} rad/s over {self.revolutions} revolutions"


def orders(t: np.ndarray, x: np.ndarray, speed: float, n_orders: int = 3, revolutions: int | None = None) -> Orders:
    """Orders 1..n_orders of x(t) at spin speed `speed` [rad/s], fitted over the last
    `revolutions` whole revolutions (default: as many as the record holds, at most 50)."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    if not (np.isfinite(speed) and speed > 0):
        raise InputError("speed", f"{speed}", "must be > 0 (orders are multiples of the spin frequency)")
    period = 2 * np.pi / speed
    whole = int(np.floor((t[-1] - t[0]) / period + 1e-9))
    if whole < 1:
        raise InputError("speed", f"{speed:g}", f"the record ({t[-1] - t[0]:.3g} s) is shorter than one revolution "
                         f"({period:.3g} s)")  # fmt: skip
    n_rev = min(whole, 50) if revolutions is None else min(int(revolutions), whole)
    dt = float(t[1] - t[0])
    keep = t > t[-1] - n_rev * period + 0.5 * dt  # one end only: both ends would count a sample twice
    tt, xx = t[keep], x[keep]
    if len(tt) < 4 * n_orders + 2:
        raise InputError("speed", f"{speed:g}", f"{len(tt)} samples per {n_rev} revolutions cannot resolve order {n_orders}")
    ks = np.arange(1, n_orders + 1)
    cols = [np.ones_like(tt)] + [f(k * speed * tt) for k in ks for f in (np.cos, np.sin)]
    A = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(A, xx, rcond=None)
    a, b = coef[1::2], coef[2::2]
    amp = np.hypot(a, b)
    phase = np.degrees(np.arctan2(-b, a))  # a cos + b sin = amp cos(theta + phase)
    spread = float(np.std(xx))
    resid = float(np.std(xx - A @ coef) / spread) if spread > 0 else 0.0
    return Orders(float(speed), tuple(int(k) for k in ks), amp, phase, float(coef[0]), n_rev, resid)


def spectrum(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(angular frequencies [rad/s], 0-peak amplitudes) of x(t), uniformly sampled."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    dt = float(t[1] - t[0])
    w = np.hanning(len(x))
    X = np.fft.rfft((x - x.mean()) * w)
    amp = 2 * np.abs(X) / w.sum()
    return 2 * np.pi * np.fft.rfftfreq(len(x), dt), amp
