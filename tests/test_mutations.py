"""Mutation tests: verification that can fail. Each mutation of the derivation is applied to a
copy of the package, the kernels are regenerated there, and `symrotor verify` must fail
(slow: about 40 s per mutation; run with `pytest -m slow`, and by `symrotor bench`)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

from tests.conftest import ROOT

COMPOSE = "symrotor/derive/compose.py"
MUTATIONS = {
    # the eccentricity coupling with the wrong sign
    "eccentricity sign": (
        'out["Me_sin"] = ops.scale(-0.5, xv + tr(xv))',
        'out["Me_sin"] = ops.scale(0.5, xv + tr(xv))',
    ),
    # the cracked plane's gyroscopic term built from the uncracked shape functions
    "gyroscopic shape functions": ('tr(n_beta_n) @ b["Mr_c"] @ n_gam_n', 'tr(n_beta_n) @ b["Mr_u"] @ n_gam_n'),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(MUTATIONS))
def test_verify_fails_for_a_mutated_derivation(name, tmp_path):
    old, new = MUTATIONS[name]
    for folder in ("symrotor", "generated", "templates", "examples"):
        shutil.copytree(ROOT / folder, tmp_path / folder, symlinks=True, ignore=shutil.ignore_patterns("__pycache__"))
    src = tmp_path / COMPOSE
    text = src.read_text()
    assert text.count(old) == 1, f"mutation {name!r} no longer applies: update the test"
    src.write_text(text.replace(old, new))
    env = os.environ | {
        "PYTHONPATH": str(tmp_path),
        "SYMROTOR_CACHE": str(tmp_path / "cache"),
        "SYMROTOR_QUIET_BUILD": "1",
    }
    run = [sys.executable, "-m", "symrotor.cli"]
    gen = subprocess.run(run + ["generate"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    assert gen.returncode == 0, gen.stderr[-2000:]
    ver = subprocess.run(run + ["verify", "--json"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    doc = json.loads(ver.stdout)
    failed = [c["name"] for c in doc["checks"] if not c["pass"]]
    assert ver.returncode == 1 and not doc["pass"] and failed, name
    assert any("quadrature" in f for f in failed), failed
