"""Crack sweep on a small local Dask cluster: results, Parquet, plot, a worker lost mid-run."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("distributed")
pq = pytest.importorskip("pyarrow.parquet")

from symrotor.analysis.modal import modal  # noqa: E402
from symrotor.detect.sweep import sweep  # noqa: E402
from symrotor.model import Crack  # noqa: E402
from tests.conftest import EXAMPLES  # noqa: E402


def test_sweep_matches_direct_modal_and_survives_a_lost_worker(example, tmp_path):
    rotor = example("ex52_cantilever_uncracked.toml")
    xs, ds = np.linspace(0.1, 0.9, 4), np.array([0.2, 0.4])
    fault = tmp_path / "worker-killed"
    res = sweep(rotor, xs, ds, 3000.0, 4, workers=2, progress=False, fault_file=str(fault))
    assert fault.exists()  # the first chunk's worker died once; its chunk was rescheduled
    assert res.frequencies.shape == (8, 4) and not np.isnan(res.frequencies).any()
    for k in (0, 5):
        direct = modal(rotor.with_cracks((Crack(res.x[k], res.depth[k]),)), 3000.0, 4).frequencies[:4]
        np.testing.assert_allclose(res.frequencies[k], direct, rtol=1e-9)
    assert np.all(res.frequencies[:, 0] <= res.baseline[0] * (1 + 1e-12))


def test_sweep_cli_writes_parquet_and_plot(tmp_path):
    out, png = tmp_path / "s.parquet", tmp_path / "s.png"
    p = subprocess.run([sys.executable, "-m", "symrotor.cli", "sweep", str(EXAMPLES / "ex52_ss_uncracked.toml"),
                        "--crack-x", "0.2:0.8:3", "--depth", "0.2:0.4:2", "--modes", "3", "--out", str(out),
                        "--plot", str(png), "--json"], capture_output=True, text=True, timeout=600)  # fmt: skip
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["scenarios"] == 6
    t = pq.read_table(out).to_pydict()
    assert set(t) == {"x", "depth", "speed", "f1", "f2", "f3"} and len(t["x"]) == 6
    assert png.read_bytes()[:4] == b"\x89PNG"
