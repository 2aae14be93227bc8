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
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "symrotor.cli",
            "sweep",
            str(EXAMPLES / "ex52_ss_uncracked.toml"),
            "--crack-x",
            "0.2:0.8:3",
            "--depth",
            "0.2:0.4:2",
            "--modes",
            "3",
            "--out",
            str(out),
            "--plot",
            str(png),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["scenarios"] == 6
    t = pq.read_table(out).to_pydict()
    assert set(t) == {"x", "depth", "speed", "f1", "f2", "f3"} and len(t["x"]) == 6
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_sweep_response_features_match_independent_solutions(example):
    """Static deflection (against `static`) and steady-state harmonic amplitude (against the
    state-space particular solution) at the loaded DOF, per scenario."""
    from symrotor.analysis.state import state_matrices
    from symrotor.analysis.static import static
    from symrotor.assembly import assemble_system, dof_index
    from symrotor.transient import parse_load
    from symrotor.transient.forcing import build_forcing
    from symrotor.transient.lti import particular

    rotor = example("ex52_cantilever_uncracked.toml")
    xs, ds = np.array([0.2, 0.6]), np.array([0.3])
    step = parse_load("step:12:v:1000", rotor)
    res = sweep(rotor, xs, ds, 3000.0, 2, workers=1, progress=False, load=step)
    assert res.feature_name == "static_n12_v" and res.feature.shape == (2,)
    for k in range(2):
        cracked = rotor.with_cracks((Crack(res.x[k], res.depth[k]),))
        direct = static(cracked, [(12, "v", 1000.0)]).displacement[11, 0]
        assert res.feature[k] == pytest.approx(direct, rel=1e-9)
        assert abs(res.feature[k]) > abs(res.feature_baseline)  # a crack softens the cantilever
    harm = parse_load("harmonic:12:w:1000:300", rotor)
    res = sweep(rotor, xs, ds, 3000.0, 2, workers=1, progress=False, load=harm)
    assert res.feature_name == "amp_n12_w"
    for k in range(2):
        system = assemble_system(rotor.with_cracks((Crack(res.x[k], res.depth[k]),)))
        A, B = state_matrices(system, 3000.0)
        _, h = particular(system, build_forcing(system, [harm], rotor), 3000.0, A, B)
        nf = len(system.free)
        at = int(np.flatnonzero(system.free == dof_index(12, "w"))[0])
        assert res.feature[k] == pytest.approx(abs(h[0][0][nf + at]), rel=1e-9)


def test_sweep_cli_force_feature_and_bad_force(tmp_path):
    out, png = tmp_path / "s.parquet", tmp_path / "s.png"
    base = [
        sys.executable,
        "-m",
        "symrotor.cli",
        "sweep",
        str(EXAMPLES / "ex52_ss_uncracked.toml"),
        "--crack-x",
        "0.2:0.8:2",
        "--depth",
        "0.3:0.3:1",
        "--modes",
        "2",
        "--workers",
        "1",
        "--out",
        str(out),
    ]
    p = subprocess.run(
        [*base, "--force", "step:6:v:1000", "--plot", str(png), "--json"], capture_output=True, text=True, timeout=600
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["feature"]["column"] == "static_n6_v" and d["feature"]["uncracked"] > 0
    t = pq.read_table(out).to_pydict()
    assert set(t) == {"x", "depth", "speed", "f1", "f2", "static_n6_v"}
    assert all(v > d["feature"]["uncracked"] for v in t["static_n6_v"])
    out.unlink()
    for force, needle in (("impulse:6:v:1", "step (static) or harmonic"), ("step:1:v:1", "held by a support")):
        p = subprocess.run([*base, "--force", force], capture_output=True, text=True, timeout=600)
        assert p.returncode == 2 and needle in p.stderr, p.stderr
        assert not out.exists()


def test_a_small_grid_runs_in_process():
    """A grid that would be done before a local cluster starts is not sent to Dask (it was 20 s
    of cluster start for 1 s of work): workers = 1 and its numbers are the direct modal ones."""
    from symrotor.model import load_rotor

    rotor = load_rotor(EXAMPLES / "ex52_cantilever_uncracked.toml")
    res = sweep(rotor, np.array([0.2, 0.5]), np.array([0.3]), 3000.0, 3, workers=2, progress=False)
    assert res.workers == 1
    for x, f in zip(res.x, res.frequencies, strict=True):
        ref = modal(rotor.with_cracks((Crack(float(x), 0.3),)), 3000.0, 3).frequencies[:3]
        np.testing.assert_allclose(f, ref, rtol=1e-9)


def test_a_distributed_sweep_says_each_warning_once(example, capfd):
    """Cracks that reach the Nelson-McVaugh rotor's bore warn (the solid-section compliance
    is used there): each distinct warning once, in the client, not printed by every worker
    in its own format."""
    rotor = example("ex53_nelson_mcvaugh_uncracked.toml")
    xs, ds = np.array([0.11, 0.12, 0.35]), np.array([0.3, 0.5])  # three hollow elements
    with pytest.warns(UserWarning, match="reaches the bore") as said:
        res = sweep(rotor, xs, ds, 2000.0, 2, workers=2, progress=False, in_process=False)
    assert res.workers == 2 and not np.isnan(res.frequencies).any()
    messages = [str(w.message) for w in said if "reaches the bore" in str(w.message)]
    assert len(messages) == len(set(messages)) >= 2  # one per distinct section and depth, once
    assert "UserWarning" not in capfd.readouterr().err
