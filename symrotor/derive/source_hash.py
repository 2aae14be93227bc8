"""Hash of the derivation's inputs: the source of `symrotor.derive` (sorted, byte-exact)."""

from __future__ import annotations

import hashlib
from pathlib import Path

_DERIVE_DIR = Path(__file__).resolve().parent


def source_files(directory: Path = _DERIVE_DIR) -> list[Path]:
    """Python sources that define the derivation, sorted by name."""
    return sorted(p for p in directory.glob("*.py"))


def hash_files(files: list[Path], root: Path | None = None, names: list[str] | None = None) -> str:
    """sha256 over (name, content) of each file, in the given order; names default to the
    paths relative to `root`."""
    h = hashlib.sha256()
    names = names or [p.relative_to(root).as_posix() for p in files]
    for p, name in zip(files, names, strict=True):
        h.update(name.encode())
        h.update(b"\0")
        h.update(p.read_bytes().replace(b"\r\n", b"\n"))
        h.update(b"\0")
    return h.hexdigest()


def inputs_hash() -> str:
    """Hash of everything generation depends on: the element spec, the derive/ and generate/
    sources and the templates (the same names in a checkout and in a wheel)."""
    from symrotor.paths import templates_dir

    pkg = _DERIVE_DIR.parent
    files, names = [pkg / "spec.py"], ["symrotor/spec.py"]
    for folder, label in (
        (pkg / "derive", "symrotor/derive"),
        (pkg / "generate", "symrotor/generate"),
        (templates_dir(), "templates"),
    ):
        for f in sorted(folder.glob("*.jinja" if label == "templates" else "*.py")):
            files.append(f)
            names.append(f"{label}/{f.name}")
    return hash_files(files, names=names)


def derivation_hash() -> str:
    """Hex digest identifying the symbolic derivation (changes whenever its source does)."""
    return hash_files(source_files(), _DERIVE_DIR)
