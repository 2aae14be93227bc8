"""What a result did not meet, said once: a warning per public call, never from the calls an
analysis makes to another inside it (`quietly`).

The CLI prints each warning as one line `symrotor: warning: ...` on stderr; the result carries
the same facts as data (`unstable`, `crack_state`, ...) for `--json` and Python.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

_QUIET: ContextVar[bool] = ContextVar("symrotor_quiet_notices", default=False)


def notice(message: str) -> None:
    """Warn with `message` (a UserWarning), unless an enclosing analysis is `quietly` calling."""
    if not _QUIET.get():
        warnings.warn(message, UserWarning, stacklevel=3)


@contextmanager
def quietly() -> Iterator[None]:
    """The analyses called inside say nothing: their caller says it once, for the whole."""
    token = _QUIET.set(True)
    try:
        yield
    finally:
        _QUIET.reset(token)
