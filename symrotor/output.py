"""Atomic output: every file the program writes goes to a temporary name, then is renamed."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from symrotor.model.errors import InputError


def _check_target(path: Path, option: str) -> None:
    parent = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise InputError(option, str(path), "is a directory")
    if not parent.exists():
        raise InputError(option, str(path), f"folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise InputError(option, str(path), f"folder {parent} is not writable")


@contextlib.contextmanager
def atomic_path(path: str | Path, option: str = "--out") -> Iterator[Path]:
    """Yield a temporary path next to `path`; rename onto it only if the block succeeds."""
    path = Path(path)
    _check_target(path, option)
    fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", prefix=f".{path.name}.",
                               suffix=path.suffix)  # fmt: skip
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


def write_text(path: str | Path, text: str, option: str = "--out") -> None:
    with atomic_path(path, option) as tmp:
        tmp.write_text(text)


def write_json(path: str | Path, obj: object, option: str = "--out") -> None:
    write_text(path, json.dumps(obj, indent=2) + "\n", option)


def save_figure(fig, path: str | Path, option: str = "--plot") -> None:
    """Save a matplotlib figure atomically as PNG, then close it."""
    import matplotlib.pyplot as plt

    with atomic_path(path, option) as tmp:
        fig.savefig(tmp, dpi=120, format="png", bbox_inches="tight")
    plt.close(fig)
