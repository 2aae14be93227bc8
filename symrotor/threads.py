"""BLAS threads for symrotor's dense linear algebra.

symrotor's dense matrices are small (state spaces of a few hundred, dense up to 1200), and on
them OpenBLAS's threads cost more than they give: on 2 cores, measured in one run on
Nelson-McVaugh, one full-order step response 0.129 -> 0.057 s, a reduced one 0.152 -> 0.045 s,
a 40-speed Campbell 0.92 -> 0.73 s, and identification from 12 frequencies 14.7 -> 5.7 s.
The public numerical entry points therefore run with 1 BLAS thread, restoring the caller's
setting on return; SYMROTOR_BLAS_THREADS=N sets another limit, 0 leaves the threads alone.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from typing import TypeVar

F = TypeVar("F", bound=Callable)
_controller = None


def blas_threads() -> int:
    """The limit from SYMROTOR_BLAS_THREADS (default 1; 0 = no limit)."""
    try:
        return max(0, int(os.environ.get("SYMROTOR_BLAS_THREADS", "1")))
    except ValueError:
        return 1


def _get_controller():
    global _controller
    if _controller is None:
        import scipy.linalg  # noqa: F401  (load scipy's BLAS before the libraries are listed)
        from threadpoolctl import ThreadpoolController

        _controller = ThreadpoolController()
    return _controller


def limited_blas(fn: F) -> F:
    """Run `fn` with the BLAS thread limit of `blas_threads()`."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        n = blas_threads()
        if n == 0:
            return fn(*args, **kwargs)
        with _get_controller().limit(limits=n, user_api="blas"):
            return fn(*args, **kwargs)

    return wrapper  # type: ignore[return-value]


__all__ = ["blas_threads", "limited_blas"]
