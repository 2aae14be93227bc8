"""The bad-input corpus: each file gets one line `symrotor: error: FILE: key: problem`, exit 2."""

from __future__ import annotations

import json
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


def test_no_traceback_without_debug_and_traceback_with_it(capsys):
    """In process (the entry point's own process is tested by the interrupt tests): one line
    and exit 2 without --debug; with it the error itself propagates, for Python to print its
    traceback."""
    from symrotor.errors import InputError

    bad = str(CORPUS / "crack_depth_high.toml")
    assert main(["modal", bad]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    with pytest.raises(InputError, match="crack"):
        main(["--debug", "modal", bad])


@pytest.mark.parametrize("depth", ["0.7", "0.99", "0.9999999999999999"])
def test_crack_deeper_than_the_compliance_law_is_refused(tmp_path, capsys, depth):
    """Beyond a/D 0.5 the strip integral diverges: a nearly cut shaft is never reported healthy."""
    text = (CORPUS / "crack_depth_high.toml").read_text().replace("depth = 1.2", f"depth = {depth}")
    f = tmp_path / "deep.toml"
    f.write_text(text)
    assert main(["modal", str(f), "--modes", "2", "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"symrotor: error: {f}: crack[0].depth: ") and "diverges" in err[0]
