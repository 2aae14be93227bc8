"""The installed source hash of each derivation stage (`spec.DERIVATIONS`), without loading
SymPy or CasADi: what the manifest records and the loader checks."""

from __future__ import annotations

from importlib import import_module

from symrotor.spec import DERIVATIONS


def derivation_hashes() -> dict[str, str]:
    """{derivation: the hex digest of its installed source}."""
    return {key: import_module(module).derivation_hash() for key, module in DERIVATIONS.items()}
