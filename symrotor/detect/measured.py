"""Measurement files for `symrotor identify`: natural frequencies (JSON or TOML) or a time
response (the CSV of `symrotor response`, any subset of its columns).

Frequencies: {"frequencies": [{"speed": W [rad/s], "values": [rad/s, ...]}, ...]} in JSON, or
the same as TOML ([[frequencies]] tables with speed and values). Rigid-body modes excluded.
Response: a header `t,n{node}_{dof},...` then one row per sample, t uniformly spaced from 0 [s],
displacements [m] and rotations [rad]; the loads that produced it are given separately.
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from symrotor.io import parse_channel, read_text
from symrotor.model import DOF_NAMES, InputError, Rotor
from symrotor.transient.forcing import Load

MAX_VALUES = 60  # measured frequencies per speed (each one a mode the model must solve for)
MAX_SPEEDS = 200


@dataclass(frozen=True)
class Measurement:
    """Measured damped natural frequencies, lowest first, per spin speed."""

    speeds: list[float]
    values: list[np.ndarray]  # rad/s, lowest first per speed


@dataclass(frozen=True)
class ResponseMeasurement:
    """A measured time response at some DOFs, and the loads that produced it."""

    t: np.ndarray  # (nt,) s, uniform from 0
    channels: list[tuple[int, str]]  # (node, dof) per column
    values: np.ndarray  # (nt, n_channels) [m or rad]
    loads: list[Load]




def load_frequencies(path: str, text: str) -> Measurement:
    try:
        d = tomllib.loads(text) if path.endswith(".toml") else json.loads(text)
    except RecursionError:
        raise InputError(path, "", "nested too deeply") from None
    except (ValueError, tomllib.TOMLDecodeError) as exc:
        kind = "TOML" if path.endswith(".toml") else "JSON"
        raise InputError(path, "", f"not valid {kind} ({str(exc).splitlines()[0]})") from None
    if not isinstance(d, dict) or not isinstance(d.get("frequencies"), list) or not d["frequencies"]:
        raise InputError(path, "frequencies", 'expected {"frequencies": [{"speed": W, "values": [...]}]}')
    if len(d["frequencies"]) > MAX_SPEEDS:
        raise InputError(path, "frequencies", f"{len(d['frequencies'])} speeds; at most {MAX_SPEEDS}")
    speeds, values = [], []
    for i, item in enumerate(d["frequencies"]):
        key = f"frequencies[{i}]"
        if not isinstance(item, dict) or "speed" not in item or "values" not in item:
            raise InputError(path, key, 'expected {"speed": W, "values": [rad/s, ...]}')
        if isinstance(item["speed"], bool) or not isinstance(item["speed"], int | float) or not np.isfinite(item["speed"]):
            raise InputError(path, f"{key}.speed", "expected a finite number [rad/s]")
        ok = isinstance(item["values"], list) and all(isinstance(v, int | float) and not isinstance(v, bool)
                                                      for v in item["values"])  # fmt: skip
        v = np.asarray(item["values"], dtype=float) if ok else np.array([])
        if v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise InputError(path, f"{key}.values", "expected a non-empty list of positive frequencies [rad/s]")
        if v.size > MAX_VALUES:
            raise InputError(path, f"{key}.values", f"{v.size} frequencies; at most {MAX_VALUES} per speed")
        speeds.append(float(item["speed"]))
        values.append(np.sort(v))
    return Measurement(speeds, values)


def load_response(path: str, text: str, rotor: Rotor, loads: list[Load]) -> ResponseMeasurement:
    lines = text.splitlines()
    if not lines:
        raise InputError(path, "", "empty file")
    header = [h.strip() for h in lines[0].split(",")]
    if header[0] != "t":
        raise InputError(path, "t", "the first column must be t [s] (the CSV of `symrotor response`)")
    if len(header) < 2:
        raise InputError(path, "", "no measured channel: expected columns n{node}_{dof} after t")
    channels = []
    for h in header[1:]:
        ch = parse_channel(h)
        if ch is None:
            raise InputError(path, h, f"not a channel name: expected n{{node}}_{{dof}}, dof one of {', '.join(DOF_NAMES)}")
        if not 1 <= ch[0] <= rotor.n_nodes:
            raise InputError(path, h, f"node {ch[0]} does not exist in the rotor (nodes 1..{rotor.n_nodes})")
        if ch in channels:
            raise InputError(path, h, "column appears twice")
        channels.append(ch)
    rows = []
    for i, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != len(header):
            raise InputError(path, f"line {i}", f"{len(cells)} values, expected {len(header)}")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise InputError(path, f"line {i}", "a value is not a number") from None
    data = np.asarray(rows, dtype=float).reshape(-1, len(header))
    if len(data) < 3:
        raise InputError(path, "t", "at least 3 samples are needed")
    if not np.all(np.isfinite(data)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(data), axis=1))[0]) + 2
        raise InputError(path, f"line {bad}", "NaN or infinite value")
    t = data[:, 0]
    dt = (t[-1] - t[0]) / (len(t) - 1)
    if abs(t[0]) > 1e-9 * max(dt, 1e-300) or dt <= 0 or np.abs(np.diff(t) - dt).max() > 1e-6 * dt:
        raise InputError(path, "t", "samples must be uniformly spaced and start at t = 0")
    return ResponseMeasurement(np.arange(len(t)) * dt, channels, data[:, 1:], loads)


def load_measured(path: str, rotor: Rotor, loads: list[Load] | None = None) -> Measurement | ResponseMeasurement:
    """A frequency file (.json, .toml) or, with the `loads` used, a response CSV (.csv)."""
    p = Path(path)
    text = read_text(path, "measurement file")
    if path.endswith(".csv"):
        if not loads:
            raise InputError("--force", "", f"a measured response ({p.name}) needs the --force loads that produced it")
        return load_response(path, text, rotor, loads)
    if loads:
        raise InputError("--force", loads[0].label(), "loads go with a measured response (.csv), not with frequencies")
    return load_frequencies(path, text)


__all__ = ["Measurement", "ResponseMeasurement", "load_measured"]
