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

from symrotor.io import channel_name, parse_response_csv
from symrotor.model import InputError, Rotor
from symrotor.model.reading import read_text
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
        if (
            isinstance(item["speed"], bool)
            or not isinstance(item["speed"], int | float)
            or not np.isfinite(item["speed"])
        ):
            raise InputError(path, f"{key}.speed", "expected a finite number [rad/s]")
        ok = isinstance(item["values"], list) and all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in item["values"]
        )
        v = np.asarray(item["values"], dtype=float) if ok else np.array([])
        if v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise InputError(path, f"{key}.values", "expected a non-empty list of positive frequencies [rad/s]")
        if v.size > MAX_VALUES:
            raise InputError(path, f"{key}.values", f"{v.size} frequencies; at most {MAX_VALUES} per speed")
        speeds.append(float(item["speed"]))
        values.append(np.sort(v))
    return Measurement(speeds, values)


def load_response(path: str, text: str, rotor: Rotor, loads: list[Load]) -> ResponseMeasurement:
    t, channels, data = parse_response_csv(path, text)
    for node, dof in channels:
        if not 1 <= node <= rotor.n_nodes:
            raise InputError(
                path, channel_name(node, dof), f"node {node} does not exist in the rotor (nodes 1..{rotor.n_nodes})"
            )
    return ResponseMeasurement(t, channels, data, loads)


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
