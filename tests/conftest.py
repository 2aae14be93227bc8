"""Shared fixtures: example rotors, and a per-session cache folder for compiled kernels."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
DATA = Path(__file__).resolve().parent / "data"


def pytest_configure(config):
    # Compiled kernels go to a cache inside the test session unless the user set one.
    os.environ.setdefault("SYMROTOR_CACHE", str(ROOT / ".pytest_cache" / "symrotor-cache"))


@pytest.fixture
def example():
    from symrotor.model import load_rotor

    return lambda name: load_rotor(EXAMPLES / name)
