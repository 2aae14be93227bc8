"""Crack sweep on a small local Dask cluster: results, Parquet, plot, a worker lost mid-run."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

pytest.importorskip("distributed")
pq = pytest.importorskip("pyarrow.parquet")
from distributed.diagnostics.plugin import WorkerPlugin  # noqa: E402

from symrotor.analysis.modal import modal  # noqa: E402
from symrotor.detect.sweep import sweep  # noqa: E402
from symrotor.model import Crack  # noqa: E402
from tests.conftest import EXAMPLES, run_cli  # noqa: E402


class KillFirstChunk(WorkerPlugin):
    """A Dask worker plugin (fault injection lives here, not in the sweep): the worker that
    starts the first chunk leaves a marker and exits abruptly, as a crashed machine would."""

    def __init__(self, marker: str):
        self.marker = marker

    def transition(self, key, start, finish, **kwargs):
        import os

        if finish == "executing" and str(key).startswith("symrotor-sweep-0-") and not os.path.exists(self.marker):
            open(self.marker, "w").close()
            os._exit(17)


# a local cluster of two worker processes (4-5 CPU-s to start); the default run's twins: the
# in-process sweep (test_a_small_grid_runs_in_process) and the in-process Monte Carlo
@pytest.mark.slow
def test_sweep_matches_direct_modal_survives_a_lost_worker_and_says_each_warning_once(example, tmp_path, capfd):
    """One cluster for the distributed checks (its start is most of their cost)."""
    import cloudpickle
    from distributed import Client, LocalCluster

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers need not import tests
    rotor = example("ex52_cantilever_uncracked.toml")
    xs, ds = np.linspace(0.1, 0.9, 4), np.array([0.2, 0.4])
    fault = tmp_path / "worker-killed"
    import dask

    with (
        dask.config.set({"distributed.worker.multiprocessing-method": "fork"}),  # workers start with our imports
        LocalCluster(n_workers=2, threads_per_worker=1, scheduler_port=0, dashboard_address=":0") as cluster,
        Client(cluster) as client,
    ):
        client.register_plugin(KillFirstChunk(str(fault)), name="kill-first-chunk")
        res = sweep(rotor, xs, ds, 3000.0, 4, scheduler=cluster.scheduler_address, progress=False)
        client.wait_for_workers(2, timeout=60)  # the killed worker's nanny restarted it
        _says_each_warning_once(example, capfd, cluster.scheduler_address)  # on the same cluster
        _monte_carlo_on_the_cluster_is_the_one_in_process(example, cluster.scheduler_address)
    assert fault.exists()  # the first chunk's worker died once; its chunk was rescheduled
    assert res.frequencies.shape == (8, 4) and not np.isnan(res.frequencies).any()
    for k in (0, 5):
        direct = modal(rotor.with_cracks((Crack(res.x[k], res.depth[k]),)), 3000.0, 4).frequencies[:4]
        np.testing.assert_allclose(res.frequencies[k], direct, rtol=1e-9)
    assert np.all(res.frequencies[:, 0] <= res.baseline[0] * (1 + 1e-12))


@pytest.mark.parametrize(
    ("address", "text"),
    [
        ("not a url", "not a Dask scheduler address"),
        ("tcp://127.0.0.1", "not a Dask scheduler address"),
        ("tcp://127.0.0.1:99999", "not a Dask scheduler address"),
    ],
)
def test_a_malformed_scheduler_address_is_named(address, text):
    from symrotor.detect.sweep import scheduler_address
    from symrotor.errors import InputError

    with pytest.raises(InputError) as info:
        scheduler_address(address)
    assert info.value.source == "scheduler" and text in info.value.problem


def test_a_peer_that_is_not_dask_is_named(capfd, tmp_path):
    """A loopback server that answers with HTTP bytes: distributed would read them as a frame
    length ("out of memory"); the sweep says there is no Dask scheduler there, in one line."""
    import socket
    import threading

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(4)
    port = srv.getsockname()[1]

    def serve():
        while True:
            try:
                c, _ = srv.accept()
            except OSError:
                return
            with c:
                c.sendall(b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhello" * 64)

    threading.Thread(target=serve, daemon=True).start()
    from symrotor.cli import main

    rotor_file = EXAMPLES / "ex52_cantilever_uncracked.toml"
    address = f"tcp://127.0.0.1:{port}"
    argv = ["sweep", str(rotor_file), "--crack-x", "0.2:0.8:2", "--depth", "0.2:0.4:2", "--speed", "100"]
    argv += ["--out", str(tmp_path / "s.parquet")]
    try:
        rc = main([*argv, "--scheduler", address])
    finally:
        srv.close()
    err = capfd.readouterr().err
    assert rc == 2, err
    assert (
        err.strip()
        == f"symrotor: error: --scheduler: {address}: no Dask scheduler at this address (the peer does not speak Dask)"
    )


def test_sweep_cli_writes_parquet_and_plot(tmp_path):
    out, png = tmp_path / "s.parquet", tmp_path / "s.png"
    p = run_cli(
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
    p = run_cli(*base, "--force", "step:6:v:1000", "--plot", str(png), "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["feature"]["column"] == "static_n6_v" and d["feature"]["uncracked"] > 0
    t = pq.read_table(out).to_pydict()
    assert set(t) == {"x", "depth", "speed", "f1", "f2", "static_n6_v"}
    assert all(v > d["feature"]["uncracked"] for v in t["static_n6_v"])
    out.unlink()
    for force, needle in (("impulse:6:v:1", "step (static) or harmonic"), ("step:1:v:1", "held by a support")):
        p = run_cli(*base, "--force", force)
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


def _says_each_warning_once(example, capfd, address: str) -> None:
    """Cracks that reach the Nelson-McVaugh rotor's bore warn (the solid-section compliance
    is used there): each distinct warning once, in the client, not printed by every worker
    in its own format."""
    rotor = example("ex53_nelson_mcvaugh_uncracked.toml")
    xs, ds = np.array([0.11, 0.12, 0.35]), np.array([0.3, 0.5])  # three hollow elements
    with pytest.warns(UserWarning, match="reaches the bore") as said:
        res = sweep(rotor, xs, ds, 2000.0, 2, scheduler=address, progress=False)
    assert res.workers == 2 and not np.isnan(res.frequencies).any()
    messages = [str(w.message) for w in said if "reaches the bore" in str(w.message)]
    assert len(messages) == len(set(messages)) >= 2  # one per distinct section and depth, once
    assert "UserWarning" not in capfd.readouterr().err


def _monte_carlo_on_the_cluster_is_the_one_in_process(example, address: str) -> None:
    """The detectability's Monte Carlo in tasks on the cluster gives the in-process numbers
    exactly (the same draws and noise per sample, whoever measures it)."""
    from symrotor.detect.detectability import detectability
    from symrotor.model import Rotor

    d = example("ex52_cantilever_uncracked.toml").to_dict()
    d["shaft"][0]["n_elements"] = 4
    rotor = Rotor.from_dict(d)
    args = (rotor, [0.3], [0.05, 0.1], [0.0], 2, 1e-3, {"material.E": 0.02}, 0.1, "montecarlo", 20)
    here, there = detectability(*args), detectability(*args, scheduler=address)
    np.testing.assert_array_equal(there.pod, here.pod)
    assert there.false_alarm_measured == here.false_alarm_measured and 0 < here.pod.max()


@pytest.mark.slow  # a cluster whose workers each set up the identification (IPOPT) first: 10 s
def test_the_identification_on_samples_on_a_cluster_is_the_one_in_process(example):
    """`detectability(identified=...)` on two local workers finds what it finds in process."""
    from symrotor.detect.detectability import detectability
    from symrotor.model import Rotor

    d = example("ex52_cantilever_uncracked.toml").to_dict()
    d["shaft"][0]["n_elements"] = 4
    args = (Rotor.from_dict(d), [0.3], [0.3], [0.0, 3000.0], 3, 1e-5, None, 0.1, "montecarlo", 10)
    here, there = detectability(*args, identified=2), detectability(*args, workers=2, identified=2)
    for key in ("pod", "bias_x", "bias_depth", "spread_x_sampled", "not_found"):
        np.testing.assert_array_equal(getattr(there, key), getattr(here, key))


SWEEP_BLOCKED = """
import signal
import sys
import distributed
import symrotor.detect.sweep
from symrotor.cli import entry

signal.signal(signal.SIGINT, signal.default_int_handler)  # as at a terminal, even if started ignoring it

symrotor.detect.sweep.LOCAL_SECONDS = 0.0  # the local cluster always starts (no grid is sized as in-process)

plain = distributed.as_completed

def blocked(futures, *a, **k):  # the cluster is up and the chunks are submitted: Ctrl-C now
    print("ready", flush=True)
    sys.stdin.read()
    return plain(futures, *a, **k)

distributed.as_completed = blocked
sys.argv = ["symrotor", "sweep", sys.argv[1], "--crack-x", "0.05:0.95:60", "--depth", "0.05:0.5:60",
            "--speed", "100", "--out", sys.argv[2]]
sys.exit(entry())
"""


@pytest.mark.slow
def test_an_interrupted_sweep_shuts_its_cluster_down_in_one_line(tmp_path):
    """Two Ctrl-C while the local cluster runs: exit 130, one line, no worker log or traceback,
    no output written."""
    from tests.conftest import interrupted

    out = tmp_path / "s.parquet"
    rc, err = interrupted(SWEEP_BLOCKED, str(EXAMPLES / "ex52_cantilever_uncracked.toml"), str(out), times=2)
    assert rc == 130, err
    assert err.strip().splitlines()[-1] == "symrotor: error: interrupted", err
    assert "Traceback" not in err and "WARNING" not in err and "distributed" not in err, err
    assert not out.exists()
