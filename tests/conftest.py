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
    # One BLAS thread for the session and its child processes, set before numpy loads: the
    # tests that call internals are not inside an entry point's limit, and a second BLAS
    # thread spinning on small products cost 11 % more CPU for no wall time (the thread tests
    # raise the count themselves to see a limit applied)
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")


@pytest.fixture
def example():
    from symrotor.model import load_rotor

    return lambda name: load_rotor(EXAMPLES / name)


def interrupted(code: str, *args: str, timeout: float = 120, times: int = 1) -> tuple[int, str]:
    """Run `code` in a child Python with `args`; once it prints "ready" (where it blocks on
    the pipe the test holds), send SIGINT `times` times; (its exit status, its stderr)."""
    import signal
    import subprocess
    import sys

    proc = subprocess.Popen(
        [sys.executable, "-c", code, *args],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout.readline() == "ready\n"
    for _ in range(times):
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=timeout)
    return proc.returncode, err


def run_cli(*args: str):
    """`symrotor ARGS` in this process (its imports and kernels already loaded), as
    subprocess.run would report it: .returncode, .stdout, .stderr."""
    import contextlib
    import io
    import types

    from symrotor.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main([str(a) for a in args])
    return types.SimpleNamespace(returncode=rc, stdout=out.getvalue(), stderr=err.getvalue())
