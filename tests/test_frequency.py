"""Frequency-domain analyses against independent references: the dense complex solve of
(K + i W (C + W G) - W^2 M) X = F, the half-power rule 1/(2 zeta), and the closed-form
critical speeds of a spinning simply supported Timoshenko shaft."""

from __future__ import annotations

import json
import tempfile
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from symrotor.analysis.critical import critical_speeds
from symrotor.analysis.harmonic import frf, orbit_axes, unbalance_response
from symrotor.analysis.modal import modal
from symrotor.assembly import assemble_system, dof_index
from symrotor.cli import main
from symrotor.model import Rotor, load_rotor
from tests.conftest import EXAMPLES

UNB = EXAMPLES / "ex53_nelson_mcvaugh_unbalance.toml"


def cross_coupled_damped() -> Rotor:
    d = tomllib.loads(UNB.read_text())
    for b in d["bearing"]:
        b.update(cyz=300.0, czy=-150.0, czz=2500.0)  # anisotropic, cross-coupled damping
    return Rotor.from_dict(d, "cross")


def test_unbalance_equals_the_dense_complex_solve_with_cross_coupled_damped_bearings():
    rotor = cross_coupled_damped()
    speeds = np.array([500.0, 1500.0, 1715.0, 3000.0])
    res = unbalance_response(rotor, speeds, nodes=[1, 5])
    system = assemble_system(rotor)
    M, G, K, C = (m.toarray() for m in (system.M, system.G, system.K, system.C))
    free = system.free
    disk = rotor.disk[0]
    for i, W in enumerate(speeds):
        Z = K - W**2 * M + 1j * W * (C + W * G)
        F = np.zeros(len(M), complex)
        F[dof_index(disk.node, "v")] = disk.unbalance * W**2
        F[dof_index(disk.node, "w")] = -1j * disk.unbalance * W**2
        X = np.zeros(len(M), complex)
        X[free] = np.linalg.solve(Z[np.ix_(free, free)], F[free])
        for k, node in enumerate([1, 5]):
            got = res.X[i, k]
            want = X[dof_index(node, "v") : dof_index(node, "v") + 5]
            np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12 * np.abs(want).max())


def test_orbit_axes_of_circles_and_lines():
    major, minor = orbit_axes(np.array([1.0 + 0j]), np.array([-1j]))  # forward circle of radius 1
    assert major[0] == pytest.approx(1.0) and minor[0] == pytest.approx(1.0)
    major, minor = orbit_axes(np.array([2.0 + 0j]), np.array([0j]))  # a line of half-length 2
    assert major[0] == pytest.approx(2.0) and minor[0] == pytest.approx(0.0, abs=1e-15)


def test_peak_amplification_factor_is_one_over_twice_the_damping_ratio():
    rotor = load_rotor(UNB)
    speeds = np.linspace(1550.0, 1900.0, 701)
    res = unbalance_response(rotor, speeds, nodes=[5])
    peak = max((p for p in res.peaks if p.dof == "v"), key=lambda p: p.amplitude)
    fwd = [m for m in modal(rotor, peak.speed, 6).modes if m.whirl == "forward"]
    mode = min(fwd, key=lambda m: abs(m.frequency - peak.speed))
    assert mode.frequency == pytest.approx(peak.speed, rel=0.01)
    assert peak.amplification_factor == pytest.approx(1 / (2 * mode.damping_ratio), rel=0.1)
    assert peak.separation_margin == pytest.approx(100 * abs(peak.speed - 2000.0) / 2000.0)


def _timoshenko_critical(n: int, forward: bool, E=2.068e11, rho=7833.0, nu=0.3, D=0.1016, L=1.27) -> float:
    """Spinning simply supported Timoshenko shaft, mode n, whirl = spin: with u = U sin kx,
    psi = Psi cos kx, (kGA k^2 - rho A W^2)(EI k^2 + kGA + c rho I W^2) = (kGA k)^2,
    c = 1 forward (gyroscopic stiffening 2 rho I W w - rho I w^2), c = -3 backward."""
    G = E / (2 * (1 + nu))
    A, I = np.pi * D**2 / 4, np.pi * D**4 / 64
    kap = 6 * (1 + nu) / (7 + 6 * nu)
    k = n * np.pi / L
    c = 1.0 if forward else -3.0
    coeffs = [
        -rho * A * c * rho * I,
        kap * G * A * k**2 * c * rho * I - rho * A * (E * I * k**2 + kap * G * A),
        kap * G * A * k**2 * (E * I * k**2 + kap * G * A) - (kap * G * A * k) ** 2,
    ]
    r = np.roots(coeffs)
    return float(np.sqrt(r[(np.abs(r.imag) < 1e-9) & (r.real > 0)].real.min()))


def test_critical_speeds_match_the_spinning_timoshenko_shaft():
    d = tomllib.loads((EXAMPLES / "ex51_uniform_ss.toml").read_text())
    d["shaft"][0]["n_elements"] = 24
    d["support"][1]["node"] = 25
    rotor = Rotor.from_dict(d)
    ref = {
        (1, True): _timoshenko_critical(1, True),
        (1, False): _timoshenko_critical(1, False),
        (2, True): _timoshenko_critical(2, True),
        (2, False): _timoshenko_critical(2, False),
    }
    cs = critical_speeds(rotor, 1.0, 1.2 * ref[(2, True)])
    got = {(c.whirl, round(c.speed)) for c in cs}
    assert len(cs) == 4, got
    for (n, fwd), want in ref.items():
        near = min((c for c in cs if c.whirl == ("forward" if fwd else "backward")), key=lambda c: abs(c.speed - want))
        assert near.speed == pytest.approx(want, rel=3e-4), (n, fwd, near.speed, want)


def test_frf_full_is_the_complex_solve_and_reduced_meets_its_tolerance():
    rotor = load_rotor(EXAMPLES / "ex53_nelson_mcvaugh_uncracked.toml")
    freqs = np.linspace(50.0, 6000.0, 120)
    full = frf(rotor, (5, "v"), (1, "w"), freqs, 2000.0, "full")
    s = assemble_system(rotor)
    M, G, K, C = (x.toarray() for x in (s.M, s.G, s.K, s.C))
    f = s.free
    for j in (0, 37, 119):
        w = freqs[j]
        Z = (K - w**2 * M + 1j * w * (C + 2000.0 * G))[np.ix_(f, f)]
        F = np.zeros(len(f), complex)
        F[np.searchsorted(f, dof_index(5, "v"))] = 1.0
        x = np.linalg.solve(Z, F)[np.searchsorted(f, dof_index(1, "w"))]
        assert full.H[j] == pytest.approx(x, rel=1e-9)
    red = frf(rotor, (5, "v"), (1, "w"), freqs, 2000.0, "reduced", tol=0.01)
    assert red.error_estimate <= 0.01 and red.coordinates_kept < 2 * len(f)
    err = np.abs(red.H - full.H) / np.abs(full.H).max()
    assert err.max() < 0.01


def test_cli_unbalance_frf_critical_json(tmp_path, capsys):
    assert (
        main(
            [
                "unbalance",
                str(UNB),
                "--speeds",
                "500:3000:60",
                "--nodes",
                "5",
                "--json",
                "--plot",
                str(tmp_path / "b.png"),
                "--polar",
                str(tmp_path / "p.png"),
            ]
        )
        == 0
    )
    d = json.loads(capsys.readouterr().out)
    assert len(d["speed"]) == 60 and {r["dof"] for r in d["response"]} == {"v", "w"}
    assert set(d["peaks"][0]) == {"node", "dof", "speed", "amplitude", "amplification_factor", "separation_margin"}
    assert (tmp_path / "b.png").stat().st_size > 0 and (tmp_path / "p.png").stat().st_size > 0
    assert main(["frf", str(UNB), "--input", "5:v", "--output", "5:v", "--freqs", "10:3000:50", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["magnitude"]) == 50 and d["method"] == "full"
    assert main(["critical", str(UNB), "--max-speed", "3000", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["slope"] == 1.0 and {c["whirl"] for c in d["critical_speeds"]} == {"forward", "backward"}
    assert main(["unbalance", str(EXAMPLES / "ex51_uniform_ss.toml"), "--speeds", "1:2:3"]) == 2
    assert "no disk has an unbalance" in capsys.readouterr().err


def test_point_unbalance_at_any_node_adds_to_the_disks(tmp_path, capsys):
    """--unbalance NODE:MAG:PHASE (SPEC): a point unbalance U at phase p is the force
    U W^2 (cos p, sin p) rotating at W, the same as a disk's of the same U and phase; linear, so
    two of them add."""
    import json

    from symrotor.cli import main

    src = EXAMPLES / "ex53_nelson_mcvaugh_unbalance.toml"
    rotor = load_rotor(src)
    disk = next(d for d in rotor.disk if d.unbalance)
    speeds = np.linspace(500.0, 3000.0, 6)
    base = unbalance_response(rotor, speeds, nodes=[disk.node, 3])
    bare = replace(rotor, disk=tuple(replace(d, unbalance=0.0) for d in rotor.disk))
    point = unbalance_response(bare, speeds, nodes=[disk.node, 3], unbalance=[(disk.node, disk.unbalance, disk.phase)])
    np.testing.assert_allclose(point.X, base.X, rtol=1e-12, atol=0)
    both = unbalance_response(rotor, speeds, nodes=[3], unbalance=[(3, 2e-4, 90.0)])
    only = unbalance_response(bare, speeds, nodes=[3], unbalance=[(3, 2e-4, 90.0)])
    np.testing.assert_allclose(both.X, base.X[:, 1:] + only.X, rtol=1e-8, atol=1e-18)
    assert (
        main(["unbalance", str(src), "--speeds", "500:3000:6", "--nodes", "3", "--unbalance", "3:2e-4:90", "--json"])
        == 0
    )
    doc = json.loads(capsys.readouterr().out)
    v = next(r for r in doc["response"] if r["node"] == 3 and r["dof"] == "v")
    np.testing.assert_allclose(v["amplitude"], np.abs(both.X[:, 0, 0]), rtol=1e-12)
    assert main(["unbalance", str(src), "--speeds", "500:3000:6", "--unbalance", "99:1e-4:0"]) == 2
    assert "--unbalance" in capsys.readouterr().err


def test_a_rotor_free_in_space_keeps_its_momentum_and_says_it_has_no_peak(capsys):
    """No bearings: below the first free-free bending mode the unbalance response has no
    peak, and the CLI says so in one line instead of printing an empty table. Closed form
    (momentum): the translation mode phi has phi'K = phi'G = 0, so -W^2 phi'M u = phi'F and
    |phi'M u| = U, the unbalance [kg m], at every speed."""
    rotor = load_rotor(EXAMPLES / "ex53_nelson_mcvaugh_unbalance.toml")
    free = replace(rotor, bearing=())
    disk = next(d for d in free.disk if d.unbalance)
    speeds = np.linspace(100.0, 2000.0, 5)
    nodes = list(range(1, free.n_nodes + 1))
    res = unbalance_response(free, speeds, nodes=nodes)
    assert res.peaks == []
    M = assemble_system(free).M.toarray()
    phi = np.zeros(M.shape[0])
    phi[[dof_index(n, "v") for n in nodes]] = 1.0
    u = np.zeros((len(speeds), M.shape[0]), complex)
    for k, n in enumerate(nodes):
        for d in range(5):
            u[:, dof_index(n, d)] = res.X[:, k, d]
    np.testing.assert_allclose(np.abs(u @ M @ phi), disk.unbalance, rtol=1e-9)
    import re

    with tempfile.TemporaryDirectory() as tmp:
        ff = Path(tmp) / "free.toml"
        ff.write_text(
            re.sub(r"\[\[bearing\]\][^\[]*", "", (EXAMPLES / "ex53_nelson_mcvaugh_unbalance.toml").read_text())
        )
        all_nodes = ",".join(map(str, nodes))
        assert main(["unbalance", str(ff), "--speeds", "100:2000:5", "--nodes", all_nodes]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    big = res.largest
    assert out == [
        f"no resonance peak between 100 and 2000 rad/s; the largest amplitude is {big.amplitude:.4e} m "
        f"({big.dof} at node {big.node}, {big.speed:g} rad/s)"
    ]


def test_undamped_crossings_match_the_spinning_timoshenko_shaft_and_the_root_search():
    """The direct eigenproblem K u = W^2 (M - i G) u gives the same forward and backward
    critical speeds as the closed form of the spinning Timoshenko shaft, and as the Campbell
    root search on the same model."""
    from symrotor.analysis.critical import undamped_crossings

    d = tomllib.loads((EXAMPLES / "ex51_uniform_ss.toml").read_text())
    d["shaft"][0]["n_elements"] = 24
    d["support"][1]["node"] = 25
    rotor = Rotor.from_dict(d)
    s = assemble_system(rotor)
    K, M, G = (s.reduced(k).toarray() for k in ("K", "M", "G"))
    top = 1.2 * _timoshenko_critical(2, True)
    found = undamped_crossings(K, M, G, 1.0, top, s.expand)
    for n in (1, 2):
        for fwd in (True, False):
            want = _timoshenko_critical(n, fwd)
            near = min(
                (w for w, kind in found if kind == ("forward" if fwd else "backward")), key=lambda w: abs(w - want)
            )
            assert near == pytest.approx(want, rel=3e-4), (n, fwd, near, want)
    searched = critical_speeds(rotor, 1.0, top)
    np.testing.assert_allclose([w for w, _ in found], [c.speed for c in searched], rtol=1e-8)
    assert [kind for _, kind in found] == [c.whirl for c in searched]


def test_the_critical_speed_map_equals_the_root_search_at_every_stiffness():
    """Nelson-McVaugh on isotropic undamped bearings: the map's forward critical speeds (one
    eigenproblem per stiffness on a model assembled once) against the Campbell root search
    on the rotor rebuilt at each stiffness."""
    from symrotor.analysis.critical import critical_speed_map, isotropic_bearings

    rotor = load_rotor(EXAMPLES / "ex53_nelson_mcvaugh_uncracked.toml")
    stiff = np.array([1e6, 1e7, 1e8])
    got = critical_speed_map(rotor, stiff, 3000.0, n_modes=4)
    for k, row in zip(stiff, got["critical_speeds"], strict=True):
        ref = critical_speeds(isotropic_bearings(rotor, float(k)), 1.0, 3000.0, 4, samples=31)
        want = [c.speed for c in ref if c.whirl in ("forward", "forward+backward")][:4]
        np.testing.assert_allclose(row, want, rtol=1e-7)
        assert row, k
