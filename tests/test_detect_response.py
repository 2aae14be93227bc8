"""Mode-shape and time-response sensitivities (exact vs finite differences), and crack
identification from a measured time response."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from symrotor.detect.identify import identify, synthetic_response
from symrotor.detect.measured import ResponseMeasurement, load_measured
from symrotor.detect.response_sensitivity import response_sensitivity
from symrotor.detect.sensitivity import sensitivity
from symrotor.detect.shape_sensitivity import shape_sensitivity
from symrotor.model import Crack, InputError
from symrotor.transient import parse_load, response
from tests.conftest import EXAMPLES, run_cli

SS = EXAMPLES / "ex52_ss_uncracked.toml"
STEPS = (("x", 1e-6), ("depth", 1e-6), ("angle", 1e-4))


def run(*args):
    return run_cli(*args)


def shifted(rotor, key: str, h: float):
    c = rotor.crack[0]
    return rotor.with_cracks((replace(c, **{key: getattr(c, key) + h}),))


@pytest.mark.parametrize(
    "load,speed", [("step:5:v:1000", 3000.0), ("impulse:6:w:1", 0.0), ("harmonic:6:v:1000:800", 3000.0)]
)
def test_response_sensitivity_vs_finite_differences(example, load, speed):
    r = example("ex52_ss_uncracked.toml").with_cracks((Crack(0.3, 0.4, 30.0),))
    r = replace(r, speed=speed)
    loads = [parse_load(load, r)]
    dt, n = 2e-5, 300
    t = np.arange(n + 1) * dt
    rs = response_sensitivity(r, loads, t)
    base = response(r, loads, n * dt, dt).displacement
    assert np.abs(rs.displacement - base).max() <= 1e-9 * np.abs(base).max()
    for j, (key, h) in enumerate(STEPS):
        fd = (
            response(shifted(r, key, h), loads, n * dt, dt).displacement
            - response(shifted(r, key, -h), loads, n * dt, dt).displacement
        ) / (2 * h)
        err = np.abs(rs.derivative[..., j] - fd).max() / np.abs(fd).max()
        assert err < 1e-5, (key, err)
        assert np.abs(fd).max() > 0


def test_mode_shape_sensitivity_vs_finite_differences(example):
    r = example("ex52_ss_uncracked.toml").with_cracks((Crack(0.3, 0.4, 30.0),))
    ss = shape_sensitivity(r, 3000.0, 4)
    s = sensitivity(r, 3000.0, 4)
    # the bordered system's d lambda is the eigenvalue perturbation of `sensitivity`
    np.testing.assert_allclose(ss.d_eigenvalue.imag, s.derivative, rtol=0, atol=1e-10 * np.abs(s.derivative).max())
    rows = np.arange(len(ss.reference_dof))
    for j, (key, h) in enumerate(STEPS):
        up, dn = shape_sensitivity(shifted(r, key, h), 3000.0, 4), shape_sensitivity(shifted(r, key, -h), 3000.0, 4)
        norm = [x.shapes / x.shapes[rows, ss.reference_dof][:, None] for x in (up, dn)]  # same normalization DOF
        fd = (norm[0] - norm[1]) / (2 * h)
        assert np.abs(ss.derivative[..., j] - fd).max() < 1e-5 * np.abs(fd).max(), key
    assert np.allclose(ss.shapes[rows, ss.reference_dof], 1.0)


def _wrapped(a: float, b: float) -> float:
    d = (a - b) % 180.0
    return min(d, 180.0 - d)


def test_identify_from_noisy_response_recovers_position_depth_and_angle(example):
    rotor = example("ex52_ss_uncracked.toml")
    loads = [parse_load("step:5:v:1000", rotor)]
    true = Crack(0.3, 0.35, 30.0)
    meas = synthetic_response(rotor, true, loads, [(4, "v"), (4, "w"), (9, "v"), (9, "w")], 0.004, 2e-5, 0.01, seed=2)
    res = identify(rotor, meas, noise=0.01, n_starts=2)
    assert res.crack is not None and res.identifiable and res.observable["angle"]
    assert abs(res.crack["x"] - true.x) < 0.02 * rotor.length
    assert abs(res.crack["depth"] - true.depth) < 0.03
    assert _wrapped(res.crack["angle"], true.angle) < 3.0
    # the reported uncertainty covers the error (4 sigma) and the residual is the noise
    for k in ("x", "depth"):
        assert abs(res.crack[k] - getattr(true, k)) < 4 * res.uncertainty[k] + 1e-4
    assert res.residual == pytest.approx(0.01, rel=0.1)
    assert res.uncracked_residual > 10 * res.residual


@pytest.mark.slow  # 5-6 s; the API twin: test_identify_from_noisy_response_recovers_position_depth_and_angle
def test_identify_cli_from_response_csv(tmp_path):
    """The CSV of `symrotor response` (a subset of its columns) and the --force used."""
    cracked = tmp_path / "cracked.toml"
    cracked.write_text(SS.read_text() + "\n[[crack]]\nx = 0.62\ndepth = 0.4\nangle = 60.0\n")
    csv = tmp_path / "resp.csv"
    p = run("response", str(cracked), "--force", "step:5:v:1000", "--t-end", "0.003", "--dt", "2e-5", "--out", str(csv))
    assert p.returncode == 0, p.stderr
    lines = [line for line in csv.read_text().splitlines() if not line.startswith("#")]  # its metadata lines
    head = lines[0].split(",")
    keep = [0] + [head.index(c) for c in ("n3_v", "n3_w", "n8_v", "n8_w")]
    sub = tmp_path / "measured.csv"
    sub.write_text("\n".join(",".join(row.split(",")[k] for k in keep) for row in lines) + "\n")
    png = tmp_path / "id.png"
    p = run(
        "identify",
        str(SS),
        "--measured",
        str(sub),
        "--force",
        "step:5:v:1000",
        "--noise",
        "1e-3",
        "--starts",
        "2",
        "--plot",
        str(png),
        "--json",
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["measurement"] == "response" and d["identifiable"]
    assert abs(d["crack"]["x"] - 0.62) < 0.02 and abs(d["crack"]["depth"] - 0.4) < 0.03
    assert _wrapped(d["crack"]["angle"], 60.0) < 3.0
    assert set(d["uncertainty"]) >= {"x", "depth"}
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_identify_from_response_without_crack_reports_none(example):
    rotor = example("ex52_ss_uncracked.toml")
    loads = [parse_load("step:5:v:1000", rotor)]
    res0 = response(rotor, loads, 0.003, 2e-5)
    y = np.stack([res0.series(4, "v"), res0.series(9, "v")], axis=1)
    y = y * (1 + 1e-4 * np.random.default_rng(0).standard_normal(y.shape))
    res = identify(rotor, ResponseMeasurement(res0.t, [(4, "v"), (9, "v")], y, loads), noise=1e-3)
    assert res.crack is None and res.uncracked_residual < 1e-3


def test_frequencies_leave_the_angle_unestimated(example):
    """Isotropic supports: the angle does not change the frequencies, so it is not estimated."""
    from symrotor.detect.identify import FrequencyFit, angle_observable, synthetic

    rotor = example("ex52_cantilever_uncracked.toml")
    meas = synthetic(rotor, Crack(0.42, 0.35, 50.0), [0.0], 4, 0.0)
    assert not angle_observable(FrequencyFit(rotor, meas), rotor)


def test_measured_files_are_checked(example, tmp_path):
    rotor = example("ex52_ss_uncracked.toml")
    loads = [parse_load("step:5:v:1", rotor)]
    cases = {
        "a.csv": ("t,n4_v\n0,0\n1e-5,1\n", None, "--force"),
        "b.csv": ("x,n4_v\n0,0\n1,1\n2,2\n", loads, "first column must be t"),
        "c.csv": ("t,n4_q\n0,0\n1,1\n2,2\n", loads, "not a channel name"),
        "d.csv": ("t,n40_v\n0,0\n1,1\n2,2\n", loads, "node 40 does not exist"),
        "e.csv": ("t,n4_v\n0,0\n1,1\n3,2\n", loads, "uniformly spaced"),
        "f.csv": ("t,n4_v\n0,0\n1,nan\n2,2\n", loads, "line 3: NaN"),
        "g.csv": ("t,n4_v\n0,0\n1,1,1\n2,2\n", loads, "line 3: 3 values"),
        "h.json": ('{"frequencies": [{"speed": 0, "values": [-1]}]}', None, "positive frequencies"),
        "i.json": ('{"frequencies": [{"speed": 0, "values": [100]}]}', loads, "loads go with a measured response"),
        "j.toml": ("[[frequencies]]\nspeed = 0\nvalues = 'x'\n", None, "positive frequencies"),
    }
    for name, (text, ld, needle) in cases.items():
        f = tmp_path / name
        f.write_text(text)
        with pytest.raises(InputError, match=needle.replace("(", r"\(")):
            load_measured(str(f), rotor, ld)
        assert f.read_text() == text
    good = tmp_path / "ok.toml"
    good.write_text("[[frequencies]]\nspeed = 0.0\nvalues = [300.0, 100.0]\n")
    assert load_measured(str(good), rotor).values[0].tolist() == [100.0, 300.0]


def test_identify_cli_bad_measured_is_one_line_exit_2(tmp_path):
    f = tmp_path / "m.csv"
    f.write_text("t,n4_v\n0,0\n1e-5,1\n2e-5,2\n")
    p = run("identify", str(SS), "--measured", str(f))
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "--force" in lines[0], p.stderr


def test_sensitivity_cli_response_csv_and_shapes(tmp_path):
    cracked = tmp_path / "cracked.toml"
    cracked.write_text(SS.read_text() + "\n[[crack]]\nx = 0.3\ndepth = 0.4\nangle = 20.0\n")
    out, png = tmp_path / "ds.csv", tmp_path / "ds.png"
    p = run(
        "sensitivity",
        str(cracked),
        "--force",
        "step:5:v:1000",
        "--t-end",
        "0.002",
        "--dt",
        "2e-5",
        "--out",
        str(out),
        "--plot",
        str(png),
        "--json",
    )
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["n_samples"] == 101 and set(d["peak_derivative"]) == {"x", "depth", "angle"}
    head = out.read_text().splitlines()[0].split(",")
    assert head[0] == "t" and head[1] == "dx_n1_v" and len(head) == 1 + 3 * 12 * 5
    assert png.read_bytes()[:4] == b"\x89PNG"
    p = run("sensitivity", str(cracked), "--modes", "2", "--shapes", "--json")
    assert p.returncode == 0, p.stderr
    m = json.loads(p.stdout)["modes"]
    assert len(m) == 2 and set(m[0]["d_shape"]) == {"x", "depth", "angle"} and len(m[0]["shape"]) == 60
    p = run("sensitivity", str(cracked), "--out", str(tmp_path / "x.csv"))
    assert p.returncode == 2 and "goes with --force" in p.stderr
