"""Stage 3 — element kernels: compiled C from a hash-keyed cache, else serialized CasADi.

`element(...)` evaluates one element; `element_batch(params)` evaluates many in one call;
`load(name)` gives a registered kernel with its spec (`.params(**physical)`, `.index`, `.groups`).
The checked-in `generated/` must match the installed derivation (hash in the manifest);
when it does not, `KernelStaleError` says to run `symrotor generate`.
"""

from symrotor.kernels.api import (
    CompiledElement,
    ElementMatrices,
    element,
    element_batch,
    element_params,
    group_sums,
    load,
    shear_coefficient,
)
from symrotor.kernels.loader import KernelError, KernelStaleError, active_tier, load_kernel

__all__ = [
    "CompiledElement",
    "ElementMatrices",
    "KernelError",
    "KernelStaleError",
    "active_tier",
    "element",
    "element_batch",
    "element_params",
    "group_sums",
    "load",
    "load_kernel",
    "shear_coefficient",
]
