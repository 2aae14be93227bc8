"""The bad-input corpus: each file gets one line `symrotor: error: FILE: key: problem`, exit 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from symrotor.cli import main

CORPUS = Path(__file__).resolve().parent / "bad_inputs"
EXPECTED = json.loads((CORPUS / "expected.json").read_text())


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_corpus_file(name, capsys):
    path = CORPUS / name
    before = path.read_bytes()
    status = main(["modal", str(path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(err) == 1, err
    assert err[0].startswith(f"symrotor: error: {path}: ") and EXPECTED[name] in err[0], err[0]
    assert path.read_bytes() == before  # the input is never modified


def test_corpus_is_large_enough():
    assert len(EXPECTED) >= 30


def test_no_traceback_without_debug_and_traceback_with_it():
    bad = str(CORPUS / "crack_depth_high.toml")
    p = subprocess.run([sys.executable, "-m", "symrotor.cli", "modal", bad], capture_output=True, text=True)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    p = subprocess.run([sys.executable, "-m", "symrotor.cli", "--debug", "modal", bad], capture_output=True, text=True)
    assert "Traceback" in p.stderr


@pytest.mark.parametrize("depth", ["0.7", "0.99", "0.9999999999999999"])
def test_crack_deeper_than_the_compliance_law_is_refused(tmp_path, capsys, depth):
    """Beyond a/D 0.5 the strip integral diverges: a nearly cut shaft is never reported healthy."""
    text = (CORPUS / "crack_depth_high.toml").read_text().replace("depth = 1.2", f"depth = {depth}")
    f = tmp_path / "deep.toml"
    f.write_text(text)
    assert main(["modal", str(f), "--modes", "2", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"symrotor: error: {f}: crack[0].depth: ") and "diverges" in err[0]
