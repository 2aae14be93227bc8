"""Where the checked-in artifacts live: `generated/` and `templates/` at the project root."""

from __future__ import annotations

import os
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parent.parent
_PACKAGE = Path(__file__).resolve().parent


def _located(name: str) -> Path:
    """The project's top-level folder in a checkout, else the copy a wheel ships (_name)."""
    top = PROJECT_ROOT / name
    return top if top.is_dir() else _PACKAGE / f"_{name}"


def generated_dir() -> Path:
    """The checked-in generated kernels (override with SYMROTOR_GENERATED)."""
    return Path(os.environ.get("SYMROTOR_GENERATED") or _located("generated"))


def templates_dir() -> Path:
    return _located("templates")


def examples_dir() -> Path:
    return _located("examples")
