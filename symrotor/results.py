"""One protocol for every analysis result (frozen dataclasses, SI units):

    as_dict()     JSON-ready dictionary (what `--json` prints)
    rows()        a flat table, one dict per row; to_frame() makes it a pandas DataFrame
    plot(path)    a matplotlib figure, saved as PNG when `path` is given (Plottable results)
    save(path)    the result as JSON data, every array kept (complex too); Result.load(path)
    repr          one short line

`save` writes {"symrotor_result": class name, "format": 1, "data": ...}; `load` rebuilds only
registered result classes (every subclass of Result), so a result file is data, never code.
"""

from __future__ import annotations

import json
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

FORMAT = 1
_REGISTRY: dict[str, type] = {}


class Result:
    """Mixin for result dataclasses: subclasses define `as_dict`, `rows` and `_summary`."""

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        _REGISTRY[cls.__name__] = cls

    def as_dict(self) -> dict:  # pragma: no cover - every subclass defines it
        raise NotImplementedError(type(self).__name__)

    def rows(self) -> list[dict]:
        """Flat table rows (default: the dictionary as one row of its scalar entries)."""
        return [{k: v for k, v in self.as_dict().items() if isinstance(v, int | float | str | bool) or v is None}]

    def to_frame(self):
        """`rows()` as a pandas DataFrame (pandas is optional: pip install pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_frame() needs pandas (pip install pandas); rows() gives the same table") from None
        return pd.DataFrame(self.rows())

    def _summary(self) -> str:
        return ""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._summary()})"

    def save(self, path: str | Path) -> None:
        """Write the result as JSON data (atomically; never over an input)."""
        from symrotor.io import write_text

        doc = {"symrotor_result": type(self).__name__, "format": FORMAT, "data": _encode(self)}
        write_text(path, json.dumps(doc, separators=(",", ":")) + "\n", key="save")

    @classmethod
    def load(cls, path: str | Path) -> Result:
        """The result saved at `path` (its own class; `cls` checks it when not Result)."""
        from symrotor.errors import InputError
        from symrotor.model.reading import read_text

        text = read_text(path, "symrotor result file", limit=2 * 1024**3)
        try:
            doc = json.loads(text)
            name = doc["symrotor_result"]
            if doc.get("format") != FORMAT or name not in _REGISTRY:
                raise ValueError(f"unknown result {name!r} (format {doc.get('format')})")
            out = _decode(doc["data"])
        except (ValueError, KeyError, TypeError) as exc:
            raise InputError(str(path), "", f"not a symrotor result file ({exc})") from None
        if cls is not Result and not isinstance(out, cls):
            raise InputError(str(path), "symrotor_result", f"holds a {name}, not a {cls.__name__}")
        return out


class Plottable(Result):
    """A result with a figure (`figure(**options)`)."""

    def figure(self, **options: Any):  # pragma: no cover - every subclass defines it
        raise NotImplementedError(type(self).__name__)

    def plot(self, path: str | Path | None = None, **options: Any):
        """The result's figure; saved as PNG at `path` when given (atomically)."""
        fig = self.figure(**options)
        if path is not None:
            from symrotor.io import save_figure

            save_figure(fig, path)
        return fig


def _encode(x: Any) -> Any:
    if callable(getattr(x, "dense", None)):  # a factored history is stored formed
        return _encode(x.dense())
    if is_dataclass(x) and not isinstance(x, type):
        name = type(x).__name__
        if name not in _REGISTRY:
            raise TypeError(f"{name} is not a registered result type")
        return {"__result__": name, **{f.name: _encode(getattr(x, f.name)) for f in fields(x) if f.init}}
    if isinstance(x, np.ndarray):
        if np.iscomplexobj(x):
            return {
                "__array__": list(x.shape),
                "dtype": "complex",
                "re": x.real.ravel().tolist(),
                "im": x.imag.ravel().tolist(),
            }
        return {
            "__array__": list(x.shape),
            "dtype": x.dtype.str if x.dtype.kind in "biuf" else "float",
            "data": x.ravel().tolist(),
        }
    if isinstance(x, tuple):
        return {"__tuple__": [_encode(v) for v in x]}
    if isinstance(x, list):
        return [_encode(v) for v in x]
    if isinstance(x, dict):
        return {"__dict__": [[_encode(k), _encode(v)] for k, v in x.items()]}
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, complex):
        return {"__complex__": [x.real, x.imag]}
    if x is None or isinstance(x, bool | int | float | str):
        return x
    if callable(x):  # a lazily computed field (a response's velocities) is stored evaluated
        return _encode(x())
    raise TypeError(f"cannot store a {type(x).__name__}")


def _decode(x: Any) -> Any:
    if isinstance(x, list):
        return [_decode(v) for v in x]
    if not isinstance(x, dict):
        return x
    if "__result__" in x:
        cls = _REGISTRY.get(x["__result__"])
        if cls is None:
            raise ValueError(f"unknown result type {x['__result__']!r}")
        names = {f.name for f in fields(cls) if f.init}
        renamed = getattr(cls, "renamed", {})  # fields of earlier files under their new names
        return cls(**{renamed.get(k, k): _decode(v) for k, v in x.items() if renamed.get(k, k) in names})
    if "__array__" in x:
        shape = tuple(int(n) for n in x["__array__"])
        if x["dtype"] == "complex":
            return (np.array(x["re"], float) + 1j * np.array(x["im"], float)).reshape(shape)
        return np.array(x["data"], dtype=np.dtype(x["dtype"])).reshape(shape)
    if "__tuple__" in x:
        return tuple(_decode(v) for v in x["__tuple__"])
    if "__dict__" in x:
        return {_decode(k): _decode(v) for k, v in x["__dict__"]}
    if "__complex__" in x:
        return complex(*x["__complex__"])
    raise ValueError("unexpected object in a result file")


def speed_rows(speeds: np.ndarray, columns: dict[str, np.ndarray]) -> list[dict]:
    """Rows {"speed": s, name: column[i], ...} over a speed axis [rad/s]."""
    return [{"speed": float(s), **{k: _plain(v[i]) for k, v in columns.items()}} for i, s in enumerate(speeds)]


def _plain(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v
