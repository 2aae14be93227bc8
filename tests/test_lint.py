"""House rules run with the tests: ruff's lint rules and its formatter (pyproject [tool.ruff]) hold on the tree."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_ruff_check_is_clean():
    ruff = shutil.which("ruff")
    if ruff is None:
        pytest.skip("ruff is not installed (it is in the dev extra)")
    p = subprocess.run([ruff, "check", "--no-cache", str(ROOT)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stdout[-3000:]


def test_ruff_format_is_clean():
    """The tree is formatted by `ruff format` (line length 120), with no `fmt: skip` escapes."""
    ruff = shutil.which("ruff")
    if ruff is None:
        pytest.skip("ruff is not installed (it is in the dev extra)")
    p = subprocess.run(
        [ruff, "format", "--check", "--no-cache", str(ROOT)], capture_output=True, text=True, timeout=120
    )
    assert p.returncode == 0, p.stdout[-3000:]
    skips = subprocess.run(["git", "grep", "-l", "fmt: skip", "--", "*.py"], cwd=ROOT, capture_output=True, text=True)
    assert skips.stdout.strip() in ("", "tests/test_lint.py"), skips.stdout
