"""symrotor — dynamics of rotor-bearing systems with cracked shafts.

Pipeline: derive (SymPy) -> generate (CasADi, C) -> kernels (compiled, loaded) -> model
(rotor files) -> assemble -> modal / reduce -> response -> reproduce, and detect (crack
sensitivities, identification, sweeps). Heavy stages are
imported lazily, so `import symrotor` is cheap and never re-derives anything.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

__version__ = "0.1.0"

_LAZY = {
    "load_rotor": "symrotor.model",
    "Rotor": "symrotor.model",
    "assemble": "symrotor.assemble",
    "modal": "symrotor.analysis.modal",
    "static": "symrotor.analysis.static",
    "campbell": "symrotor.analysis.campbell",
    "response": "symrotor.response",
    "sensitivity": "symrotor.detect.sensitivity",
    "identify": "symrotor.detect.identify",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'symrotor' has no attribute {name!r}")


__all__ = list(_LAZY) + ["__version__"]
