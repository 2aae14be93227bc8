"""Where the checked-in artifacts live: `generated/` and `templates/` at the project root."""

from __future__ import annotations

import os
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parent.parent


def generated_dir() -> Path:
    """The checked-in generated kernels (override with SYMROTOR_GENERATED)."""
    return Path(os.environ.get("SYMROTOR_GENERATED") or PROJECT_ROOT / "generated")


def templates_dir() -> Path:
    return PROJECT_ROOT / "templates"


def examples_dir() -> Path:
    return PROJECT_ROOT / "examples"
