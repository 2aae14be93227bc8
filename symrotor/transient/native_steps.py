"""Compiled Gauss-Legendre steps for small time-varying systems (symrotor/_native/gl_steps.c).

A reduced time-varying model has tens of coordinates; stepping it from Python costs about
30 us a step in numpy calls, the arithmetic a few. The C stepper takes the weights of every
step (computed in one batch here) and runs the steps one after another. It is built once per
cache by the system compiler with the element kernel's flags, keyed by its source's hash and
the CPU; without a compiler (or with SYMROTOR_KERNEL=casadi) `available()` is False and the
callers keep the numpy path.
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import os
import warnings
from functools import cache
from pathlib import Path

import numpy as np

from symrotor.kernels.loader import (
    KernelError,
    build_library,
    close_library,
    compile_flags,
    compiler,
    cpu_fingerprint,
    library_intact,
)
from symrotor.paths import cache_dir
from symrotor.transient.crack_models import TimeVarying

SOURCE = Path(__file__).resolve().parents[1] / "_native" / "gl_steps.c"
NATIVE_MAX = 100  # coordinates: measured 5x faster than the numpy batch from 11 to 84 (Jeffcott run-up)
CHUNK_BYTES = 64 * 1024**2  # weights and loads of one call


def _target() -> Path:
    flags = compile_flags()
    ident = {
        "source": hashlib.sha256(SOURCE.read_bytes()).hexdigest(),
        "flags": flags,
        "cpu": cpu_fingerprint() if "-march=native" in flags else "",
    }
    key = hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:20]
    return cache_dir() / "native" / key / "gl_steps.so"


@cache
def _library() -> ctypes.CDLL | None:
    if os.environ.get("SYMROTOR_KERNEL") == "casadi":
        return None
    cc = compiler()
    if cc is None:
        return None
    target = _target()
    try:
        return _open(target, cc, rebuild=not library_intact(target))
    except (OSError, KernelError, AttributeError) as exc:
        # a foreign or broken cached library (a missing symbol too): quarantined and rebuilt once
        warnings.warn(f"symrotor: cached time stepper {target} unusable ({exc}); rebuilt", stacklevel=3)
    try:
        return _open(target, cc, rebuild=True)
    except (OSError, KernelError, AttributeError) as exc:
        warnings.warn(f"symrotor: compiled time stepper unusable ({exc}); stepping in numpy", stacklevel=3)
        return None


def _open(target, cc: str, rebuild: bool) -> ctypes.CDLL:
    """The stepper library at `target`, (re)built first when `rebuild`."""
    if rebuild:
        if target.exists():
            target.unlink()
        build_library(SOURCE, target, cc)
    lib = ctypes.CDLL(str(target))
    try:
        fn = lib.symrotor_gl_steps
    except AttributeError:  # a foreign library: unloaded before it is rebuilt
        close_library(lib)
        raise
    fn.restype = ctypes.c_int
    fn.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_double] + [ctypes.c_void_p] * 8
    return lib


def available() -> bool:
    return _library() is not None


def steps(tv: TimeVarying, forces: np.ndarray, tau: np.ndarray, h: float, x0: np.ndarray) -> np.ndarray:
    """States [y, y'] (len(tau) / 2, 2n) after each step of h [s] from x0, the steps' stage times
    `tau` (2 per step, in order) and the loads there `forces` (len(tau), n); `tv` must not depend
    on its state."""
    fn = _library().symrotor_gl_steps
    n = len(x0) // 2
    used = np.flatnonzero(tv.varying.any(axis=0))
    base = np.ascontiguousarray(np.stack(tv.constant), dtype=float)
    parts = np.ascontiguousarray(tv.parts[used], dtype=float)
    mask = tv.varying[:, used]
    nsteps = len(tau) // 2
    out = np.empty((nsteps, 2 * n))
    x = np.ascontiguousarray(x0, dtype=float).copy()
    work = np.empty(10 * n * n + 4 * n)
    piv = np.empty(2 * n, dtype=np.intc)
    per_step = 2 * (3 * max(len(used), 1) + n) * 8
    chunk = max(1, CHUNK_BYTES // per_step)
    ptr = lambda a: a.ctypes.data_as(ctypes.c_void_p)  # noqa: E731
    for s0 in range(0, nsteps, chunk):
        s1 = min(nsteps, s0 + chunk)
        times = tau[2 * s0 : 2 * s1]
        w = np.ascontiguousarray(np.where(mask, tv.weights_many(times)[:, :, used], 0.0))
        f = np.ascontiguousarray(forces[2 * s0 : 2 * s1], dtype=float)
        block = out[s0:s1]
        bad = fn(
            n, len(used), s1 - s0, h, ptr(base), ptr(parts), ptr(w), ptr(f), ptr(x), ptr(block), ptr(work), ptr(piv)
        )
        if bad:
            raise np.linalg.LinAlgError(f"singular Gauss-Legendre stage matrix at step {s0 + bad}")
    return out
