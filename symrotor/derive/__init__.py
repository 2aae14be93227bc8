"""Stage 1 — symbolic derivation (SymPy) of the cracked Timoshenko rotor-shaft element.

`symbolic_element()` returns the plane blocks of the element (see `element.py`), cached on
disk and keyed by a hash of this subpackage's source. Nothing here runs at import time.
"""

from symrotor.derive.element import SymbolicElement, symbolic_element
from symrotor.derive.source_hash import derivation_hash

__all__ = ["SymbolicElement", "symbolic_element", "derivation_hash"]
