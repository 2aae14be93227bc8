"""Spin speed over time: constant, or a linear run-up / coast-down.

W(t) = w0 + alpha t with alpha = (w1 - w0) / t_end [rad/s^2]; the shaft's angle is
theta(t) = w0 t + alpha t^2 / 2. Everything that turns with the shaft (unbalance, cracks in
the rotating frame, the eccentricity) follows theta(t); the gyroscopic term is W(t) G e'; the
spin acceleration adds alpha Gst e (the gyroscopic kinetic energy W e_dot^T Gst e, Lagrange)
and the unbalance's tangential force U alpha.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from symrotor.model import InputError


@dataclass(frozen=True)
class SpeedProfile:
    w0: float  # rad/s at t = 0
    w1: float  # rad/s at t_end
    t_end: float  # s

    @staticmethod
    def constant(w: float) -> SpeedProfile:
        return SpeedProfile(float(w), float(w), 1.0)

    @staticmethod
    def parse(text: str, t_end: float, option: str = "--speed-profile") -> SpeedProfile:
        """W0:W1 [rad/s] over [0, t_end]."""
        parts = str(text).split(":")
        try:
            w0, w1 = (float(x) for x in parts)
        except ValueError:
            raise InputError(option, text, "expected W0:W1 in rad/s, e.g. 0:3000") from None
        if not (np.isfinite(w0) and np.isfinite(w1)):
            raise InputError(option, text, "W0 and W1 must be finite")
        if max(abs(w0), abs(w1)) > 1e7:
            raise InputError(option, text, "a spin speed beyond 1e7 rad/s is outside the physical range")
        return SpeedProfile(w0, w1, float(t_end))

    @property
    def alpha(self) -> float:
        """Spin acceleration [rad/s^2]."""
        return (self.w1 - self.w0) / self.t_end

    @property
    def is_constant(self) -> bool:
        return self.w0 == self.w1

    @property
    def mean(self) -> float:
        return 0.5 * (self.w0 + self.w1)

    @property
    def top(self) -> float:
        return max(abs(self.w0), abs(self.w1))

    def speed(self, t: np.ndarray) -> np.ndarray:
        return self.w0 + self.alpha * np.asarray(t, dtype=float)

    def angle(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return self.w0 * t + 0.5 * self.alpha * t * t
