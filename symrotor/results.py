"""One protocol for every analysis result (frozen dataclasses, SI units):

    as_dict()     JSON-ready dictionary (what `--json` prints)
    rows()        a flat table, one dict per row; to_frame() makes it a pandas DataFrame
    plot(path)    a matplotlib figure, saved as PNG when `path` is given (Plottable results)
    save(path)    the result as JSON data, every array kept (complex too); Result.load(path)
    repr          one short line

`save` writes {"symrotor_result": class name, "format": 1, "data": ...}; `load` rebuilds only
registered result classes (every subclass of Result), so a result file is data, never code.
A path ending in .npz holds the same document with its arrays in binary (`BINARY_MIN` values
or more each): numpy's own format, read with allow_pickle=False, every array's dtype checked.
npz over netCDF/HDF5: it needs nothing beyond numpy, keeps complex arrays as they are, and
any numpy reads it; a time history's labels (t, node, dof) and units are in its JSON document.
"""

from __future__ import annotations

import io
import json
from contextvars import ContextVar
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

FORMAT = 1
_REGISTRY: dict[str, type] = {}
BINARY_MIN = 64  # values from which an array of a .npz result is stored in binary
BINARY_DTYPES = ("<f8", "<i8", "|b1", "<c16")  # the dtypes a .npz result's arrays may have
ZIP_MAGIC = b"PK\x03\x04"
# the binary arrays of the .npz file being written or read (None: a JSON file)
_BINARY: ContextVar[dict[str, np.ndarray] | None] = ContextVar("symrotor_binary_arrays", default=None)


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
        """Write the result as standard JSON data (atomically; NaN and infinities encoded by
        name). Never over an input: a file this process has read (the rotor's `source`, a
        result file it was loaded from, a measurement) is refused, as the CLI refuses it."""
        from symrotor.io import atomic_path, write_text
        from symrotor.model.reading import inputs_read

        binary = str(path).endswith(".npz")
        arrays: dict[str, np.ndarray] = {}
        token = _BINARY.set(arrays if binary else None)
        try:
            doc = {"symrotor_result": type(self).__name__, "format": FORMAT, "data": _encode(self)}
        finally:
            _BINARY.reset(token)
        text = json.dumps(doc, separators=(",", ":"), allow_nan=False) + "\n"
        if not binary:
            write_text(path, text, key="save", inputs=inputs_read())
            return
        with atomic_path(path, "save", inputs_read()) as tmp, open(tmp, "wb") as fh:
            np.savez_compressed(fh, __doc__=np.frombuffer(text.encode(), dtype=np.uint8), **arrays)

    @classmethod
    def load(cls, path: str | Path) -> Result:
        """The result saved at `path` (its own class; `cls` checks it when not Result), read
        strictly: only registered result classes, whitelisted array dtypes, sizes checked before
        any allocation, every field checked against its class."""
        from symrotor.errors import InputError
        from symrotor.model.reading import read_bytes

        raw = read_bytes(path, "symrotor result file", limit=2 * 1024**3)
        arrays = None
        try:
            if raw.startswith(ZIP_MAGIC):
                text, arrays = _binary_parts(raw)
            else:
                text = raw.decode("utf-8")
        except UnicodeDecodeError:
            raise InputError(str(path), "", "not a symrotor result file (not UTF-8 JSON nor .npz)") from None
        except (ValueError, OSError, KeyError) as exc:
            raise InputError(str(path), "", f"not a symrotor result file ({exc})") from None
        token = _BINARY.set(arrays)
        try:
            doc = json.loads(text, parse_constant=_no_constant)
            if not isinstance(doc, dict):
                raise ValueError("not a JSON object")
            name = doc.get("symrotor_result")
            if doc.get("format") != FORMAT or result_class(name) is None:
                raise ValueError(f"unknown result {short_name(name)} (format {short_name(doc.get('format'))})")
            out = _decode(doc.get("data"), 0)
            if type(out).__name__ != name:
                raise ValueError(f"its data is not a {name}")
        except RecursionError:
            raise InputError(str(path), "", "not a symrotor result file (nested too deeply)") from None
        except (ValueError, KeyError, TypeError, OverflowError) as exc:
            raise InputError(str(path), "", f"not a symrotor result file ({exc})") from None
        finally:
            _BINARY.reset(token)
        if cls is not Result and not isinstance(out, cls):
            raise InputError(str(path), "symrotor_result", f"holds a {name}, not a {cls.__name__}")
        return out


def load(path: str | Path) -> Result:
    """The result saved at `path` by `Result.save`, of whichever result class, in any process."""
    return Result.load(path)


def _binary_parts(raw: bytes) -> tuple[str, dict[str, np.ndarray]]:
    """(JSON document, arrays by name) of a .npz result file's bytes, no pickle allowed; every
    array of a whitelisted dtype (`BINARY_DTYPES`)."""
    with np.load(io.BytesIO(raw), allow_pickle=False) as z:
        if "__doc__" not in z.files:
            raise ValueError("an .npz without its symrotor document")
        arrays = {}
        for name in z.files:
            a = z[name]
            if name == "__doc__":
                if a.dtype != np.uint8 or a.ndim != 1:
                    raise ValueError("its document is not a byte string")
                continue
            if a.dtype.str not in BINARY_DTYPES or a.ndim > 8:
                raise ValueError(
                    f"array {short_name(name)} has dtype {a.dtype.str}, not one of {', '.join(BINARY_DTYPES)}"
                )
            arrays[name] = a
        return z["__doc__"].tobytes().decode("utf-8"), arrays


# Where each result class is defined: a fresh process that loads a result file imports it from
# here (a test checks that every Result subclass is listed).
RESULT_MODULES = {
    "Mode": "symrotor.analysis.modal",
    "ModalResult": "symrotor.analysis.modal",
    "CampbellResult": "symrotor.analysis.campbell",
    "StaticResult": "symrotor.analysis.static",
    "CriticalSpeed": "symrotor.analysis.critical",
    "CriticalSpeeds": "symrotor.analysis.critical",
    "Peak": "symrotor.analysis.harmonic",
    "UnbalanceResult": "symrotor.analysis.harmonic",
    "FRFResult": "symrotor.analysis.harmonic",
    "Orders": "symrotor.signals.spectrum",
    "OrderTrack": "symrotor.signals.spectrum",
    "ResponseResult": "symrotor.transient.solve",
    "PeriodicState": "symrotor.timeperiodic.steady_state",
    "PeriodicSweep": "symrotor.timeperiodic.steady_state",
    "StabilityChart": "symrotor.timeperiodic.floquet",
    "Level1Result": "symrotor.analysis.level1",
    "Identification": "symrotor.detect.identify",
    "Sensitivity": "symrotor.detect.sensitivity",
    "ResponseSensitivity": "symrotor.detect.response_sensitivity",
    "ShapeSensitivity": "symrotor.detect.shape_sensitivity",
    "SweepResult": "symrotor.detect.sweep",
    "Detectability": "symrotor.detect.detectability",
    "SavedReducedModel": "symrotor.transient.reduced_model",
}


def registered() -> dict[str, type]:
    """The result classes registered so far in this process, by name (a copy)."""
    return dict(_REGISTRY)


def result_class(name: object) -> type | None:
    """The registered result class `name`, its module imported on first use; None if unknown."""
    if not isinstance(name, str) or name not in RESULT_MODULES:
        return None
    if name not in _REGISTRY:
        from importlib import import_module

        import_module(RESULT_MODULES[name])
    return _REGISTRY.get(name)


def short_name(v: object) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _no_constant(name: str):
    raise ValueError(f"bare {name} is not JSON")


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


MAX_DEPTH = 32  # nesting of a result file's data
MAX_STRING = 1024  # characters of one fixed-size string in an array
# dtypes an array of a result file may have, with the Python types of its items
DTYPES = {"<f8": (float, int), "<i8": (int,), "|b1": (bool,), "complex": (float, int)}
NONFINITE = {"nan": float("nan"), "inf": float("inf"), "-inf": float("-inf")}


def _float(x: float) -> Any:
    """A float as JSON: finite as itself, NaN and infinities by name."""
    return x if np.isfinite(x) else {"__float__": "nan" if np.isnan(x) else ("inf" if x > 0 else "-inf")}


def _floats(a: np.ndarray) -> list:
    out = a.ravel().tolist()
    if not np.all(np.isfinite(a)):
        out = [v if np.isfinite(v) else ("nan" if np.isnan(v) else ("inf" if v > 0 else "-inf")) for v in out]
    return out


# factored histories (P Q^T) a .npz result keeps factored, and where their class is defined
FACTORED = {"LowRank": "symrotor.transient.history"}


def _encode(x: Any) -> Any:
    if callable(getattr(x, "dense", None)):  # a factored history: JSON stores it formed
        if _BINARY.get() is not None and type(x).__name__ in FACTORED and x.P.size + x.Q.size < np.prod(x.shape):
            return {"__factored__": type(x).__name__, "P": _encode(x.P), "Q": _encode(x.Q)}
        return _encode(x.dense())
    if is_dataclass(x) and not isinstance(x, type):
        name = type(x).__name__
        if name not in _REGISTRY:
            raise TypeError(f"{name} is not a registered result type")
        return {"__result__": name, **{f.name: _encode(getattr(x, f.name)) for f in fields(x) if f.init}}
    if isinstance(x, np.ndarray):
        store = _BINARY.get()
        if store is not None and x.size >= BINARY_MIN and x.dtype.kind in "fciub":
            key = f"a{len(store)}"
            kind = "<c16" if x.dtype.kind == "c" else {"b": "|b1", "i": "<i8", "u": "<i8"}.get(x.dtype.kind, "<f8")
            store[key] = np.ascontiguousarray(x, dtype=np.dtype(kind))
            return {"__binary__": key}
        if np.iscomplexobj(x):
            x = x.astype(complex)
            return {"__array__": list(x.shape), "dtype": "complex", "re": _floats(x.real), "im": _floats(x.imag)}
        if x.dtype.kind == "U":
            return {"__array__": list(x.shape), "dtype": x.dtype.str, "data": x.ravel().tolist()}
        kind = {"b": ("|b1", bool), "i": ("<i8", np.int64), "u": ("<i8", np.int64)}.get(x.dtype.kind)
        if kind is not None:
            return {"__array__": list(x.shape), "dtype": kind[0], "data": x.astype(kind[1]).ravel().tolist()}
        return {"__array__": list(x.shape), "dtype": "<f8", "data": _floats(x.astype(float))}
    if isinstance(x, tuple):
        return {"__tuple__": [_encode(v) for v in x]}
    if isinstance(x, list):
        return [_encode(v) for v in x]
    if isinstance(x, dict):
        return {"__dict__": [[_encode(k), _encode(v)] for k, v in x.items()]}
    if isinstance(x, np.generic):
        return _encode(x.item())
    if isinstance(x, complex):
        return {"__complex__": [_float(x.real), _float(x.imag)]}
    if isinstance(x, float):
        return _float(x)
    if x is None or isinstance(x, bool | int | str):
        return x
    if callable(x):  # a lazily computed field (a response's velocities) is stored evaluated
        return _encode(x())
    raise TypeError(f"cannot store a {type(x).__name__}")


def _decode(x: Any, depth: int) -> Any:
    if depth > MAX_DEPTH:
        raise ValueError(f"nested more than {MAX_DEPTH} deep")
    if isinstance(x, list):
        return [_decode(v, depth + 1) for v in x]
    if not isinstance(x, dict):
        return x
    if "__result__" in x:
        return _decode_result(x, depth)
    if "__array__" in x:
        return _decode_array(x)
    if "__factored__" in x and x["__factored__"] in FACTORED and _BINARY.get() is not None:
        from importlib import import_module

        P, Q = _decode(x.get("P"), depth + 1), _decode(x.get("Q"), depth + 1)
        if not (isinstance(P, np.ndarray) and isinstance(Q, np.ndarray) and P.ndim == Q.ndim == 2):
            raise ValueError("a factored history needs two matrices P and Q")
        if P.shape[1] != Q.shape[1] or P.dtype.kind != "f" or Q.dtype.kind != "f":
            raise ValueError(f"a factored history's P {P.shape} and Q {Q.shape} must be real with equal columns")
        return getattr(import_module(FACTORED[x["__factored__"]]), x["__factored__"])(P, Q)
    if "__binary__" in x:
        arrays = _BINARY.get()
        if arrays is None or x["__binary__"] not in arrays:
            raise ValueError(f"array {short_name(x['__binary__'])} is not in the file")
        return arrays[x["__binary__"]]
    if "__tuple__" in x and isinstance(x["__tuple__"], list):
        return tuple(_decode(v, depth + 1) for v in x["__tuple__"])
    if "__dict__" in x and isinstance(x["__dict__"], list):
        items = x["__dict__"]
        if not all(isinstance(kv, list) and len(kv) == 2 for kv in items):
            raise ValueError("a dictionary's items must be [key, value] pairs")
        out = {}
        for k, v in items:
            key = _decode(k, depth + 1)
            if not isinstance(key, str | int | float | bool | tuple) and key is not None:
                raise ValueError(f"a dictionary key cannot be a {type(key).__name__}")
            out[key] = _decode(v, depth + 1)
        return out
    if "__complex__" in x and isinstance(x["__complex__"], list) and len(x["__complex__"]) == 2:
        re, im = (_scalar_float(v) for v in x["__complex__"])
        return complex(re, im)
    if "__float__" in x:
        return _scalar_float(x)
    raise ValueError("unexpected object in a result file")


def _scalar_float(v: Any) -> float:
    if isinstance(v, dict) and set(v) == {"__float__"} and v["__float__"] in NONFINITE:
        return NONFINITE[v["__float__"]]
    if isinstance(v, int | float) and not isinstance(v, bool):
        return float(v)
    raise ValueError(f"expected a number, got {short_name(v)}")


def _decode_result(x: dict, depth: int) -> Result:
    cls = result_class(x["__result__"])
    if cls is None:
        raise ValueError(f"unknown result type {short_name(x['__result__'])}")
    init = {f.name: f for f in fields(cls) if f.init}
    renamed = getattr(cls, "renamed", {})  # fields of earlier files under their new names
    values = {renamed.get(k, k): _decode(v, depth + 1) for k, v in x.items() if renamed.get(k, k) in init}
    for name, value in values.items():
        _conforms(cls, init[name], value)
    return cls(**values)


def _decode_array(x: dict) -> np.ndarray:
    shape = x["__array__"]
    if (
        not isinstance(shape, list)
        or len(shape) > 8
        or not all(isinstance(n, int) and not isinstance(n, bool) and n >= 0 for n in shape)
    ):
        raise ValueError(f"an array's shape must be at most 8 sizes >= 0, got {short_name(shape)}")
    size = int(np.prod(shape, dtype=object))
    dtype = x.get("dtype")
    if dtype == "complex":
        parts = [x.get("re"), x.get("im")]
        if not all(isinstance(p, list) and len(p) == size for p in parts):
            raise ValueError(f"a complex array of shape {shape} needs re and im of {size} numbers")
        out = np.empty(size, complex)  # (re + 1j im would turn an infinite part into NaN)
        out.real, out.imag = ([_item_float(v) for v in p] for p in parts)
        return out.reshape(shape)
    data = x.get("data")
    if not isinstance(data, list) or len(data) != size:
        raise ValueError(f"an array of shape {shape} needs {size} values")
    if isinstance(dtype, str) and dtype.startswith("<U") and dtype[2:].isdigit() and 0 < int(dtype[2:]) <= MAX_STRING:
        if not all(isinstance(v, str) and len(v) <= int(dtype[2:]) for v in data):
            raise ValueError(f"an array of {dtype} holds only strings of at most {dtype[2:]} characters")
        return np.array(data, dtype=dtype).reshape(shape)
    if dtype not in DTYPES:
        raise ValueError(f"array dtype {short_name(dtype)} is not one of {', '.join(DTYPES)}, <U1..<U{MAX_STRING}")
    if dtype == "<f8":
        return np.array([_item_float(v) for v in data], float).reshape(shape)
    kinds = DTYPES[dtype]
    if not all(isinstance(v, kinds) and (bool not in kinds) == (not isinstance(v, bool)) for v in data):
        raise ValueError(f"an array of {dtype} holds a value of another type")
    return np.array(data, dtype=np.dtype(dtype)).reshape(shape)


def _item_float(v: Any) -> float:
    if isinstance(v, str) and v in NONFINITE:
        return NONFINITE[v]
    if isinstance(v, int | float) and not isinstance(v, bool):
        return float(v)
    raise ValueError(f"expected a number in a float array, got {short_name(v)}")


def _conforms(cls: type, f: Any, value: Any) -> None:
    """`value` fits field `f` of `cls` by its annotation (simple annotations checked; a float
    field must be finite unless its default is NaN or the class lists it in `may_be_nan`)."""
    hint = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", "")
    options = [h.strip() for h in hint.split("|")] if "[" not in hint or hint.count("|") == 0 else [hint]
    if value is None and "None" in options:
        return
    simple = {"float": float, "int": int, "str": str, "bool": bool, "np.ndarray": np.ndarray}
    known = [o for o in options if o in simple or o.split("[")[0] in ("list", "dict", "tuple")]
    if len(known) != len([o for o in options if o != "None"]):
        return  # an annotation this reader does not model (a factored history, a callable)
    for o in known:
        base = o.split("[")[0]
        if base == "float" and isinstance(value, int | float) and not isinstance(value, bool):
            default_nan = isinstance(f.default, float) and np.isnan(f.default)
            if np.isfinite(value) or default_nan or f.name in getattr(cls, "may_be_nan", ()):
                return
            raise ValueError(f"{cls.__name__}.{f.name} must be finite, got {value!r}")
        if base == "int" and isinstance(value, int) and not isinstance(value, bool):
            return
        if base == "bool" and isinstance(value, bool):
            return
        if base == "str" and isinstance(value, str):
            return
        if base == "np.ndarray" and isinstance(value, np.ndarray):
            return
        if base in ("list", "dict", "tuple") and isinstance(value, {"list": list, "dict": dict, "tuple": tuple}[base]):
            item = o[len(base) + 1 : -1] if "[" in o else ""
            if base == "list" and item in RESULT_MODULES and not all(type(v).__name__ == item for v in value):
                raise ValueError(f"{cls.__name__}.{f.name} must hold {item} results")
            return
    raise ValueError(f"{cls.__name__}.{f.name} must be {hint}, got {type(value).__name__} {short_name(value)}")


def present(**fields: Any) -> dict:
    """The `fields` that are set (not None): the optional entries of an `as_dict`
    (`crack_state` only where a crack was frozen, a `note` only where something was not met)."""
    return {k: v for k, v in fields.items() if v is not None}


def speed_rows(speeds: np.ndarray, columns: dict[str, np.ndarray]) -> list[dict]:
    """Rows {"speed": s, name: column[i], ...} over a speed axis [rad/s]."""
    return [{"speed": float(s), **{k: _plain(v[i]) for k, v in columns.items()}} for i, s in enumerate(speeds)]


def _plain(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v
