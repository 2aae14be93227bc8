"""Crack identification from measured natural frequencies (IPOPT through CasADi's nlpsol).

Unknowns p = (x [m], depth a/D); the angle is not observable from the frequencies of a rotor
whose supports are isotropic (rotating the crack only rotates the mode pair), so it is kept
at 0 and reported as such. Residuals r_j = (w_model,j(p) - w_meas,j) / w_meas,j over every
measured speed; IPOPT minimizes 1/2 |r|^2 with exact gradients (the CasADi callback returns
the Jacobian from `sensitivity`) and a limited-memory Hessian, from several starts along the
shaft. Uncertainty: cov = s^2 (J^T J)^-1 with s^2 = |r|^2 / (m - 2), floored by the stated
measurement noise. Identifiable: J^T J well conditioned and no other start reaching a
comparable residual at a distinct position (a symmetric rotor has mirror solutions).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from symrotor.analysis.modal import modal
from symrotor.detect.sensitivity import sensitivity
from symrotor.model import Crack, InputError, Rotor

DEPTH_BOUNDS = (0.02, 0.6)


@dataclass(frozen=True)
class Measurement:
    speeds: list[float]
    values: list[np.ndarray]  # rad/s, lowest first per speed


def load_measurement(path: str) -> Measurement:
    p = Path(path)
    if not p.exists():
        raise InputError(path, "", "no such file")
    try:
        d = json.loads(p.read_text())
    except (ValueError, UnicodeDecodeError) as exc:
        raise InputError(path, "", f"not valid JSON ({exc})") from None
    if not isinstance(d, dict) or not isinstance(d.get("frequencies"), list) or not d["frequencies"]:
        raise InputError(path, "frequencies", 'expected {"frequencies": [{"speed": W, "values": [...]}]}')
    speeds, values = [], []
    for i, item in enumerate(d["frequencies"]):
        key = f"frequencies[{i}]"
        if not isinstance(item, dict) or "speed" not in item or "values" not in item:
            raise InputError(path, key, 'expected {"speed": W, "values": [rad/s, ...]}')
        v = np.asarray(item["values"], dtype=float) if isinstance(item["values"], list) else np.array([])
        if v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise InputError(path, f"{key}.values", "expected a non-empty list of positive frequencies [rad/s]")
        speeds.append(float(item["speed"]))
        values.append(np.sort(v))
    return Measurement(speeds, values)


def _model(rotor: Rotor, p: np.ndarray) -> Rotor:
    return rotor.with_cracks((Crack(float(p[0]), float(p[1]), 0.0),))


def residuals(rotor: Rotor, meas: Measurement, p: np.ndarray) -> np.ndarray:
    r = _model(rotor, p)
    out = []
    for w, vals in zip(meas.speeds, meas.values, strict=True):
        f = modal(r, w, len(vals)).frequencies[: len(vals)]
        out.append((f - vals) / vals)
    return np.concatenate(out)


def jacobian(rotor: Rotor, meas: Measurement, p: np.ndarray) -> np.ndarray:
    r = _model(rotor, p)
    rows = []
    for w, vals in zip(meas.speeds, meas.values, strict=True):
        s = sensitivity(r, w, len(vals))
        rows.append(s.derivative[: len(vals), :2] / vals[:, None])
    return np.vstack(rows)


class _Residual(ca.Callback):
    """r(p) with its exact Jacobian, for IPOPT."""

    def __init__(self, rotor: Rotor, meas: Measurement):
        ca.Callback.__init__(self)
        self.rotor, self.meas = rotor, meas
        self.m = sum(len(v) for v in meas.values)
        self._cache: dict[tuple, np.ndarray] = {}
        self.construct("crack_residual", {"enable_fd": False})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(2, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.m, 1)

    def cached(self, kind: str, p: np.ndarray) -> np.ndarray:
        """CasADi asks for r and J at the same point many times: evaluate each once."""
        key = (kind, *np.round(p, 15))
        if key not in self._cache:
            fn = residuals if kind == "r" else jacobian
            self._cache[key] = fn(self.rotor, self.meas, p)
        return self._cache[key]

    def eval(self, arg):
        return [self.cached("r", np.asarray(arg[0]).ravel())]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        outer = self

        class Jac(ca.Callback):
            def __init__(self):
                ca.Callback.__init__(self)
                self.construct(name, {})

            def get_n_in(self):
                return 2

            def get_n_out(self):
                return 1

            def get_sparsity_in(self, i):
                return ca.Sparsity.dense(2, 1) if i == 0 else ca.Sparsity.dense(outer.m, 1)

            def get_sparsity_out(self, i):
                return ca.Sparsity.dense(outer.m, 2)

            def eval(self, arg):
                return [outer.cached("j", np.asarray(arg[0]).ravel())]

        self._jac = Jac()
        return self._jac


@dataclass(frozen=True)
class Identification:
    crack: dict | None
    uncertainty: dict | None
    residual: float
    identifiable: bool
    starts: list[dict]
    uncracked_residual: float

    def as_json(self) -> dict:
        return {"crack": self.crack, "uncertainty": self.uncertainty, "residual": self.residual,
                "identifiable": self.identifiable, "uncracked_residual": self.uncracked_residual,
                "starts": self.starts}  # fmt: skip


def identify(rotor: Rotor, meas: Measurement, noise: float = 1e-4, n_starts: int = 4) -> Identification:
    """Estimate (x, depth) of one crack; `noise` is the relative frequency uncertainty."""
    L = rotor.length
    base = rotor.with_cracks(())
    r0 = np.concatenate([(modal(base, w, len(v)).frequencies[: len(v)] - v) / v
                         for w, v in zip(meas.speeds, meas.values, strict=True)])  # fmt: skip
    rms0 = float(np.sqrt(np.mean(r0**2)))
    m = len(r0)
    if rms0 <= 2.0 * noise:
        return Identification(None, None, rms0, True, [], rms0)
    cb = _Residual(base, meas)
    x = ca.MX.sym("p", 2)
    res = cb(x)
    nlp = {"x": x, "f": 0.5 * ca.dot(res, res)}
    opts = {"ipopt.hessian_approximation": "limited-memory", "ipopt.print_level": 0, "print_time": False,
            "ipopt.tol": 1e-10, "ipopt.max_iter": 30, "ipopt.sb": "yes"}  # fmt: skip
    solver = ca.nlpsol("identify", "ipopt", nlp, opts)
    margin = 1e-3 * L
    lbx, ubx = [margin, DEPTH_BOUNDS[0]], [L - margin, DEPTH_BOUNDS[1]]
    starts = []
    for x0 in np.linspace(0.1, 0.9, n_starts) * L:
        sol = solver(x0=[x0, 0.3], lbx=lbx, ubx=ubx)
        p = np.asarray(sol["x"]).ravel()
        starts.append({"x0": float(x0), "x": float(p[0]), "depth": float(p[1]),
                       "rms": float(np.sqrt(2 * float(sol["f"]) / m))})  # fmt: skip
    starts.sort(key=lambda s: s["rms"])
    best = starts[0]
    p = np.array([best["x"], best["depth"]])
    J = jacobian(base, meas, p)
    s2 = max(best["rms"] ** 2 * m / max(m - 2, 1), noise**2)
    JtJ = J.T @ J
    cond = np.linalg.cond(JtJ)
    cov = s2 * np.linalg.pinv(JtJ)
    sd = np.sqrt(np.abs(np.diag(cov)))
    rivals = [s for s in starts[1:] if s["rms"] <= 2 * max(best["rms"], noise) and abs(s["x"] - best["x"]) > 0.05 * L]
    identifiable = bool(m >= 2 and cond < 1e12 and not rivals)
    crack = {"x": best["x"], "depth": best["depth"], "angle": 0.0}
    return Identification(crack, {"x": float(sd[0]), "depth": float(sd[1])}, best["rms"], identifiable, starts, rms0)


def synthetic(rotor: Rotor, crack: Crack, speeds: list[float], n: int, noise: float, seed: int = 0) -> Measurement:
    """Frequencies of `rotor` with `crack`, with relative Gaussian noise (for tests and demos)."""
    rng = np.random.default_rng(seed)
    r = rotor.with_cracks((crack,))
    vals = [modal(r, w, n).frequencies[:n] * (1 + noise * rng.standard_normal(n)) for w in speeds]
    return Measurement(list(speeds), [np.sort(v) for v in vals])


__all__ = ["Identification", "Measurement", "identify", "load_measurement", "synthetic"]
