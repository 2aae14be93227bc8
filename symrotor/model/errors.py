"""The one error type for bad user input: printed as `symrotor: error: FILE: key: problem`."""

from __future__ import annotations


class InputError(ValueError):
    """Invalid user input (rotor file, option); `source` is the file or option, `key` the field."""

    def __init__(self, source: str, key: str, problem: str):
        self.source, self.key, self.problem = source, key, problem
        super().__init__(f"{source}: {key}: {problem}" if key else f"{source}: {problem}")
