"""Every exception symrotor raises on purpose, in one leaf module that imports nothing.

Every layer imports its errors from here, so that the command line can catch them without
importing the numeric stack (`symrotor --help` loads no numpy). The CLI maps each to one line:
`InputError`, `FreeMotionError` and `EigenError` exit 2, `KernelError` exits 1.
"""

from __future__ import annotations


class InputError(ValueError):
    """Invalid user input (rotor file, option, argument); `source` is the file, option or
    parameter, `key` the field or value, `problem` what is wrong. Printed as
    `symrotor: error: SOURCE: key: problem`."""

    def __init__(self, source: str, key: str, problem: str):
        self.source, self.key, self.problem = source, key, problem
        super().__init__(f"{source}: {key}: {problem}" if key else f"{source}: {problem}")


class FreeMotionError(ValueError):
    """The stiffness is singular: the rotor can move freely (names the motion)."""


class EigenError(RuntimeError):
    """An eigenproblem that did not converge to pairs passing the residual check."""


class KernelError(RuntimeError):
    """The kernel cannot be used (missing, corrupt, failed to build or load)."""


class KernelStaleError(KernelError):
    """generated/ does not match the installed derivation."""


class CacheError(OSError):
    """The cache folder cannot be used (not a folder, not ours, not writable)."""


class CodecError(ValueError):
    """The text is not a derivation in this format."""


class UsageError(Exception):
    """A command line argparse cannot read."""


__all__ = [
    "CacheError",
    "CodecError",
    "EigenError",
    "FreeMotionError",
    "InputError",
    "KernelError",
    "KernelStaleError",
    "UsageError",
]
