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
from symrotor.results import Plottable, Result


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
        return {
            "speed": self.speed,
            "mean": self.mean,
            "revolutions": self.revolutions,
            "residual": self.residual,
            "orders": [
                {"order": k, "amplitude": float(a), "phase_deg": float(p)}
                for k, a, p in zip(self.orders, self.amplitude, self.phase_deg, strict=True)
            ],
        }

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
        raise InputError(
            "speed", f"{speed:g}", f"the record ({t[-1] - t[0]:.3g} s) is shorter than one revolution ({period:.3g} s)"
        )
    n_rev = min(whole, 50) if revolutions is None else min(int(revolutions), whole)
    dt = float(t[1] - t[0])
    keep = t > t[-1] - n_rev * period + 0.5 * dt  # one end only: both ends would count a sample twice
    tt, xx = t[keep], x[keep]
    if len(tt) < 4 * n_orders + 2:
        raise InputError(
            "speed", f"{speed:g}", f"{len(tt)} samples per {n_rev} revolutions cannot resolve order {n_orders}"
        )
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


@dataclass(frozen=True, repr=False)
class OrderTrack(Plottable):
    """Orders 1..n of a run-up or coast-down, window by window (`order_track`)."""

    speed: np.ndarray  # (n_windows,) spin speed at each window's centre [rad/s]
    time: np.ndarray  # (n_windows,) window centres (half its turns done) [s]
    orders: tuple[int, ...]
    amplitude: np.ndarray  # (n_windows, n_orders), 0-peak
    phase_deg: np.ndarray  # (n_windows, n_orders), x ~ amplitude cos(k phi + phase)
    revolutions: int  # per window
    freqs: np.ndarray  # (n_freqs,) [rad/s]: the waterfall's frequency axis
    spectra: np.ndarray  # (n_windows, n_freqs): 0-peak amplitude spectrum of each window
    unit: str = "m"

    def as_dict(self) -> dict:
        return {
            "speed": self.speed.tolist(),
            "time": self.time.tolist(),
            "revolutions_per_window": self.revolutions,
            "orders": [
                {"order": k, "amplitude": self.amplitude[:, j].tolist(), "phase_deg": self.phase_deg[:, j].tolist()}
                for j, k in enumerate(self.orders)
            ],
        }

    def rows(self) -> list[dict]:
        return [
            {
                "speed": float(s),
                "time": float(t),
                **{f"{k}X": float(self.amplitude[i, j]) for j, k in enumerate(self.orders)},
            }
            for i, (s, t) in enumerate(zip(self.speed, self.time, strict=True))
        ]

    def _summary(self) -> str:
        return f"{len(self.speed)} windows {self.speed[0]:.4g}..{self.speed[-1]:.4g} rad/s, orders {list(self.orders)}"

    def figure(self, title: str = "Order tracking"):
        from symrotor.plots import order_track_figure

        return order_track_figure(self, title)


def order_track(
    t: np.ndarray, x: np.ndarray, profile, n_orders: int = 3, revolutions: int = 4, unit: str = "m"
) -> OrderTrack:
    """Orders 1..n_orders of x(t) through a speed profile (`SpeedProfile`: run-up or
    coast-down), and each window's spectrum for the waterfall.

    Angle-domain tracking: in windows of `revolutions` whole turns of the shaft angle phi(t),
    a least-squares fit of sum_k (a_k + a'_k s) cos(k phi) + (b_k + b'_k s) sin(k phi) (plus a
    mean and drift), s = the angle from the window's centre. The drift terms take up an
    amplitude that changes linearly through the window, which would otherwise leak into the
    other orders; (a_k, b_k) is the order at the window's centre."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    phi = profile.angle(t)
    if np.any(profile.speed(t) <= 0):
        raise InputError(
            "speed_profile",
            f"{profile.w0:g}:{profile.w1:g}",
            "order tracking needs a spin speed > 0 throughout the record",
        )
    turns = phi / (2 * np.pi)
    n_win = int(np.floor((turns[-1] - turns[0]) / revolutions + 1e-9))
    if n_win < 1:
        raise InputError(
            "speed_profile",
            f"{profile.w0:g}:{profile.w1:g}",
            f"the record turns the shaft "
            f"{turns[-1] - turns[0]:.3g} times, fewer than one window of {revolutions} revolutions",
        )
    ks = np.arange(1, n_orders + 1)
    speeds, times, amps, phases, spectra = [], [], [], [], []
    length = None
    for j in range(n_win):
        lo, hi = turns[0] + j * revolutions, turns[0] + (j + 1) * revolutions
        keep = (turns >= lo) & (turns < hi)
        if keep.sum() < 8 * n_orders + 4:
            raise InputError(
                "speed_profile",
                f"{profile.w0:g}:{profile.w1:g}",
                f"{int(keep.sum())} samples in a window of {revolutions} revolutions cannot resolve order {n_orders}",
            )
        tt, pp, xx = t[keep], phi[keep], x[keep]
        c = 0.5 * (pp[0] + pp[-1])
        s = (pp - c) / max(pp[-1] - pp[0], 1e-300)
        cols = [np.ones_like(pp), s] + [g * f(k * pp) for k in ks for f in (np.cos, np.sin) for g in (1.0, s)]
        coef, *_ = np.linalg.lstsq(np.column_stack(cols), xx, rcond=None)
        a, b = coef[2::4], coef[4::4]
        # at the centre: a cos(k phi) + b sin(k phi), written about phi = c is the same form
        # (the drift terms vanish there)
        amps.append(np.hypot(a, b))
        phases.append(np.degrees(np.arctan2(-b, a)))
        t_c = float(np.interp(c, pp, tt))  # the window's centre (in angle), where (a, b) hold
        speeds.append(float(profile.speed(t_c)))
        times.append(t_c)
        length = len(xx) if length is None else min(length, len(xx))
        spectra.append(xx)
    freqs, _ = spectrum(t[:length], spectra[0][:length])
    spec = np.array([spectrum(t[:length], s[:length])[1] for s in spectra])
    return OrderTrack(
        np.array(speeds),
        np.array(times),
        tuple(int(k) for k in ks),
        np.array(amps),
        np.array(phases),
        int(revolutions),
        freqs,
        spec,
        unit,
    )
