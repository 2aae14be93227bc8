"""Stage 1 — symbolic derivation (SymPy) of the cracked Timoshenko rotor-shaft element.

`symbolic_element()` returns the plane blocks of the element (see `element.py`), cached on
disk and keyed by a hash of this subpackage's source. Nothing here runs at import time.
"""

from importlib import import_module
from typing import Any

from symrotor.derive.source_hash import derivation_hash

_LAZY = {"SymbolicElement": "symrotor.derive.element", "symbolic_element": "symrotor.derive.element"}


def __getattr__(name: str) -> Any:  # SymPy loads only when the derivation itself is asked for
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'symrotor.derive' has no attribute {name!r}")


__all__ = ["SymbolicElement", "symbolic_element", "derivation_hash"]
