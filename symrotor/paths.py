"""Where things live: the package's own data (generated kernels, templates, example rotors)
and the per-user cache.

The data folders are the package's `_generated`, `_templates`, `_examples` (symlinks to the
top-level folders in a checkout, real folders in a wheel), found through importlib.resources,
so an unrelated `generated/` beside an installed package is never picked up.

The cache (derivations, compiled kernels) is created private (0700); a cache file owned by
another user or writable by others is never loaded (`trusted`).
"""

from __future__ import annotations

import contextlib
import functools
import os
import stat
import tempfile
from importlib import resources
from pathlib import Path

from symrotor.errors import CacheError

PROJECT_ROOT = Path(__file__).resolve().parent.parent  # a source checkout's root (benchmarks/)


def _package_data(name: str) -> Path:
    return Path(str(resources.files("symrotor") / f"_{name}"))


def generated_dir() -> Path:
    """The checked-in generated kernels (override with SYMROTOR_GENERATED)."""
    return Path(os.environ.get("SYMROTOR_GENERATED") or _package_data("generated"))


def templates_dir() -> Path:
    return _package_data("templates")


def examples_dir() -> Path:
    return _package_data("examples")


def example(name: str) -> Path:
    """An example rotor file shipped with the package (e.g. "ex51_uniform_ss.toml")."""
    return examples_dir() / name


def cache_dir(create: bool = False) -> Path:
    """Per-user cache: SYMROTOR_CACHE, else the platform's user cache folder (platformdirs:
    $XDG_CACHE_HOME/symrotor or ~/.cache/symrotor on Linux, ~/Library/Caches/symrotor on macOS,
    %LOCALAPPDATA%\\symrotor\\Cache on Windows).

    With `create`, the folder is made (mode 0700) and checked to be a folder we own."""
    from platformdirs import user_cache_dir

    root = Path(os.environ.get("SYMROTOR_CACHE") or user_cache_dir("symrotor", appauthor=False))
    if create:
        make_private_dir(root)
    return root


def make_private_dir(path: Path) -> Path:
    """mkdir -p with mode 0700 for every folder it creates (the parents too); CacheError when
    `path` is not a usable folder. A folder writable by others is used with a warning (once):
    its files are loaded only when `trusted`, so what another user planted there is rebuilt."""
    missing = []
    for level in (path, *path.parents):
        if os.path.lexists(level):
            break
        missing.append(level)
    try:
        for level in reversed(missing):
            with contextlib.suppress(FileExistsError):  # made meanwhile by a concurrent call
                level.mkdir(mode=0o700)
                os.chmod(level, 0o700)  # mkdir's mode is masked by the umask
        path.mkdir(mode=0o700, exist_ok=True)
    except FileExistsError:
        raise CacheError(f"cache {path} exists and is not a folder (SYMROTOR_CACHE)") from None
    except OSError as exc:
        raise CacheError(f"cache {path} cannot be created ({exc.strerror})") from None
    if not path.is_dir():
        raise CacheError(f"cache {path} is not a folder (SYMROTOR_CACHE)")
    if not os.access(path, os.W_OK | os.X_OK):
        raise CacheError(f"cache {path} is not writable")
    if os.stat(path).st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        _say_open_cache(str(path))
    return path


@functools.cache
def _say_open_cache(path: str) -> None:
    import warnings

    warnings.warn(
        f"cache {path} is writable by others: only files you own and nobody else can write are "
        "loaded; make it private with chmod 700",
        UserWarning,
        stacklevel=4,
    )


def trusted(path: Path) -> bool:
    """True when `path` is a regular file owned by this user (or root) and not writable by
    group or others: only such cache files are loaded."""
    try:
        st = os.lstat(path)
    except OSError:
        return False
    if not stat.S_ISREG(st.st_mode):
        return False
    if hasattr(os, "getuid") and st.st_uid not in (os.getuid(), 0):
        return False
    return not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)


def write_atomic(path: Path, data: bytes | str, mode: int = 0o644) -> None:
    """Write `data` (str as UTF-8) to `path` through a temporary file in the same folder and a
    rename, with `mode` (0o600 for what the cache keeps private): a reader sees the old file or
    the new one, never part of it. The user's outputs go through `io.atomic_path`, which also
    refuses to write over an input."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode("utf-8") if isinstance(data, str) else data)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
