"""Compiled Gauss-Legendre steps for small time-varying systems (symrotor/_native/gl_steps.c),
and for cracks that breathe with the response (`breathing_steps`).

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
from symrotor.transient.gauss_legendre import GAUSS_C
from symrotor.transient.varying_system import TimeVarying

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
        fn, breathing = lib.symrotor_gl_steps, lib.symrotor_gl_breathing
    except AttributeError:  # a foreign library: unloaded before it is rebuilt
        close_library(lib)
        raise
    head = [ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_double] + [ctypes.c_void_p] * 8
    fn.restype = breathing.restype = ctypes.c_int
    fn.argtypes = head
    breathing.argtypes = head + [ctypes.c_int] + [ctypes.c_void_p] * 9
    return lib


def available() -> bool:
    return _library() is not None


def _ptr(a: np.ndarray) -> ctypes.c_void_p:
    return a.ctypes.data_as(ctypes.c_void_p)


def _dense_parts(tv: TimeVarying) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(indices of the parts that vary, the constant (3, n, n), those parts, their mask (3, k))."""
    used = np.flatnonzero(tv.varying.any(axis=0))
    base = np.ascontiguousarray(np.stack(tv.constant), dtype=float)
    return used, base, np.ascontiguousarray(tv.parts[used], dtype=float), tv.varying[:, used]


def steps(tv: TimeVarying, forces: np.ndarray, tau: np.ndarray, h: float, x0: np.ndarray) -> np.ndarray:
    """States [y, y'] (len(tau) / 2, 2n) after each step of h [s] from x0, the steps' stage times
    `tau` (2 per step, in order) and the loads there `forces` (len(tau), n); `tv` must not depend
    on its state."""
    fn = _library().symrotor_gl_steps
    n = len(x0) // 2
    used, base, parts, mask = _dense_parts(tv)
    nsteps = len(tau) // 2
    out = np.empty((nsteps, 2 * n))
    x = np.ascontiguousarray(x0, dtype=float).copy()
    work = np.empty(10 * n * n + 4 * n)
    piv = np.empty(2 * n, dtype=np.intc)
    per_step = 2 * (3 * max(len(used), 1) + n) * 8
    chunk = max(1, CHUNK_BYTES // per_step)
    ptr = _ptr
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


LAW_CODES = {"switch": 1, "moment": 2}  # the laws gl_steps.c evaluates (LAW_SWITCH, LAW_MOMENT)
CALL_STEPS = 2048  # steps per call at most: the progress bar moves between calls


def breathing_available(tv: TimeVarying, n: int) -> bool:
    """True when the compiled stepper can take the response-driven breathing of `tv` on n
    coordinates (small enough, built, and every such crack's law one it knows)."""
    known = all(c.law.name in LAW_CODES for c in tv.cracks if c.law.response_driven)
    return known and n <= NATIVE_MAX and available()


def breathing_steps(tv: TimeVarying, force, br, t0: float, h: float, x, fs, out, switching, bar, m: int) -> None:
    """Steps of h [s] from t0 [s] of a system whose cracks breathe with the response (`br`:
    `breathing_steps.Breathers`), the states after each step into out (nsteps, 2n). x and fs
    (the state and the switch states) are advanced in place. A step in which a switching
    crack's curvature changes sign is taken by `switching(step, x, fs, reached) -> (x, fs)`
    (located there; `reached`: the state the whole step reached); `bar` moves by the samples done, m steps per sample."""
    fn = _library().symrotor_gl_breathing
    n = len(x) // 2
    used, base, parts, mask = _dense_parts(tv)
    where = {p: i for i, p in enumerate(used)}
    part = np.full((len(br.index), 5), -1, dtype=np.intc)
    for r, i in enumerate(br.index):
        dK = tv.cracks[i].dK
        part[r, : dK.stop - dK.start] = [where.get(p, -1) for p in range(dK.start, dK.stop)]
    law = np.array([LAW_CODES[tv.cracks[i].law.name] for i in br.index], dtype=np.intc)
    ry, rz = (np.ascontiguousarray(r, dtype=float) for r in (br.ry, br.rz))
    work = np.empty(10 * n * n + 4 * n)
    piv = np.empty(2 * n, dtype=np.intc)
    scale, keep = np.empty(2 * max(len(used), 1)), np.empty(4 * n)
    per_step = 2 * (3 * max(len(used), 1) + n + 4 * len(br.index)) * 8
    chunk = max(1, min(CALL_STEPS, CHUNK_BYTES // per_step))
    c = np.array(GAUSS_C)
    nsteps = len(out)
    for s0 in range(0, nsteps, chunk):
        s1 = min(nsteps, s0 + chunk)
        tau = (t0 + (np.arange(s0, s1)[:, None] + c[None, :]) * h).ravel()
        starts = t0 + np.arange(s0, s1 + 1) * h
        th = tv.angles(tau)
        frac = tv.angle_fractions(tau)
        frac[:, br.index] = 1.0  # a response-driven crack's fraction is applied in C
        w = np.ascontiguousarray(np.where(mask, tv.weights_many(tau, frac)[:, :, used], 0.0))
        f = np.ascontiguousarray(force(tau), dtype=float)
        angle = lambda times: np.ascontiguousarray(  # noqa: E731
            np.stack([np.cos(times[:, br.index]), np.sin(times[:, br.index])], axis=-1)
        )
        cs0, cs = angle(tv.angles(starts)), angle(th)
        k = s0
        while k < s1:
            o = k - s0
            pointers = [base, parts, w[2 * o :], f[2 * o :], x, out[k:], work, piv]
            crack_pointers = [law, part, ry, rz, cs0[o:], cs[2 * o :], fs, scale, keep]
            rc = fn(n, len(used), s1 - k, h, *map(_ptr, pointers), len(br.index), *map(_ptr, crack_pointers))
            if rc > 0:
                raise np.linalg.LinAlgError(f"singular Gauss-Legendre stage matrix at step {k + rc}")
            if rc == 0:
                break
            j = k - rc - 1  # the step in which a crack switches
            x[:], fs[:] = switching(j, x, fs, keep[2 * n :].copy())
            out[j] = x
            k = j + 1
        bar.update(s1 // m - s0 // m)
