"""Modal analysis against closed forms and ROSS."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

from symrotor.analysis.modal import eigen, modal
from symrotor.analysis.state import state_matrices
from symrotor.assembly import assemble_system
from symrotor.kernels import shear_coefficient
from symrotor.verify import ss_shaft, timoshenko_ss_frequency, timoshenko_ss_whirl
from tests.conftest import DATA, EXAMPLES

E, NU, RHO, L, D = 2.068e11, 0.3, 7833.0, 1.27, 0.1016
G = E / (2 * (1 + NU))
KAPPA = float(shear_coefficient(NU, D))


def bending(res):
    return [m for m in res.modes if m.whirl != "torsional"]


def test_ss_shaft_frequencies_vs_timoshenko_closed_form():
    f = [m.frequency for m in bending(modal(ss_shaft(24)))][0::2][:3]
    ref = [timoshenko_ss_frequency(n, L, E, G, RHO, D, KAPPA) for n in (1, 2, 3)]
    for a, b in zip(f, ref, strict=True):
        assert abs(a - b) / b < 1e-3


def test_convergence_order_two():
    ref = timoshenko_ss_frequency(3, L, E, G, RHO, D, KAPPA)
    err = []
    for ne in (8, 16, 32):
        f = [m.frequency for m in bending(modal(ss_shaft(ne)))][0::2][2]
        err.append((f - ref) / ref)
    assert all(e > 0 for e in err)  # consistent mass, conforming: converges from above
    orders = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all((orders > 1.8) & (orders < 2.4)), orders


def test_whirl_split_vs_spinning_timoshenko_closed_form():
    res = bending(modal(ss_shaft(32, speed=400.0)))
    for n in (1, 2):
        bwd, fwd = timoshenko_ss_whirl(n, L, E, G, RHO, D, KAPPA, 400.0)
        b, f = res[2 * n - 2], res[2 * n - 1]
        assert (b.whirl, f.whirl) == ("backward", "forward")
        assert b.frequency == pytest.approx(bwd, rel=2e-4)
        assert f.frequency == pytest.approx(fwd, rel=2e-4)
        # the gyroscopic split itself, to 1 %
        assert f.frequency - b.frequency == pytest.approx(fwd - bwd, rel=1e-2)


def test_torsional_frequencies_free_fixed():
    """Torsion held at node 1 only: free-fixed rod, w_n = (2n - 1) pi / (2L) sqrt(G / rho)."""
    tors = [m.frequency for m in modal(ss_shaft(48)).modes if m.whirl == "torsional"][:2]
    for n, f in enumerate(tors, 1):
        ref = (2 * n - 1) * np.pi / (2 * L) * np.sqrt(G / RHO)
        assert f == pytest.approx(ref, rel=2e-4 * n * n)


def test_biorthonormal_and_repeated_eigenvalues():
    sys_ = assemble_system(ss_shaft(8))
    eig = eigen(sys_, 0.0)  # isotropic at rest: every bending frequency twice
    A, B = state_matrices(sys_, 0.0)
    AR = A @ eig.R
    scale = np.outer(np.linalg.norm(eig.L, axis=0), np.linalg.norm(AR, axis=0))
    LA = eig.L.T @ AR
    np.testing.assert_allclose(np.diag(LA), 1.0, atol=1e-10)
    assert np.max(np.abs(LA - np.eye(len(eig.lam))) / scale) < 1e-9
    LB = eig.L.T @ (B @ eig.R)
    assert np.max(np.abs(LB + np.diag(eig.lam)) / (scale * np.abs(eig.lam).max())) < 1e-9


def test_rigid_body_modes_reported_separately(example):
    res = modal(example("ex53_nelson_mcvaugh_uncracked.toml"))
    assert res.rigid_body_modes == 2  # free torsion: a double zero eigenvalue of the state space
    assert all(m.frequency > 100 for m in res.modes)


def _ours(rotor, speed, n):
    return [m for m in modal(rotor, speed).modes if m.whirl != "torsional"][:n]


def test_nelson_mcvaugh_against_stored_ross_numbers(example):
    ref = json.loads((DATA / "ross_nelson_mcvaugh.json").read_text())
    rotor = example("ex53_nelson_mcvaugh_uncracked.toml")
    worst = 0.0
    for entry in ref["speeds"]:
        theirs = entry["modes"][:8]
        ours = _ours(rotor, entry["speed"], len(theirs))
        for a, b in zip(ours, theirs, strict=True):
            worst = max(worst, abs(a.frequency - b["frequency"]) / b["frequency"])
            assert a.log_dec == pytest.approx(b["log_dec"], rel=1e-7, abs=1e-9)
    assert worst < 1e-9  # measured 6.7e-11 (ROSS 3.1.0, same geometry)


ROSS_PY = shutil.os.environ.get("ROSS_PYTHON", "")


@pytest.mark.skipif(
    not (ROSS_PY and shutil.os.path.exists(ROSS_PY)),
    reason="set ROSS_PYTHON to an interpreter with ross-rotordynamics 3.1.0",
)
def test_recompute_with_ross(tmp_path):
    out = tmp_path / "ross.json"
    subprocess.run(
        [
            ROSS_PY,
            str(EXAMPLES.parent / "benchmarks" / "ross_reference.py"),
            str(EXAMPLES / "ex53_nelson_mcvaugh_uncracked.toml"),
            "--speeds",
            "2000",
            "--out",
            str(out),
        ],
        check=True,
        capture_output=True,
        timeout=600,
    )
    stored = json.loads((DATA / "ross_nelson_mcvaugh.json").read_text())
    fresh = json.loads(out.read_text())["speeds"][0]["modes"]
    (old,) = [s["modes"] for s in stored["speeds"] if s["speed"] == 2000.0]
    for a, b in zip(fresh, old, strict=True):
        assert a["frequency"] == pytest.approx(b["frequency"], rel=1e-9)


@pytest.mark.parametrize("beam", ["rayleigh", "euler-bernoulli"])
def test_beam_theories_against_their_closed_forms(beam):
    """Simply supported shaft, 24 elements: Euler-Bernoulli w = k^2 sqrt(EI / rho A), k = n pi / L;
    Rayleigh (rotary inertia, no shear) the same over sqrt(1 + k^2 I / A). Both from the one
    Timoshenko derivation (shear-rigid limit; rotary inertia dropped for Euler-Bernoulli)."""
    from symrotor.model import Rotor

    d = ss_shaft(24).to_dict()
    d["shaft"][0]["beam"] = beam
    rotor = Rotor.from_dict(d)
    assert Rotor.from_dict(rotor.to_dict()).shaft[0].beam == beam
    area, inertia = np.pi * D**2 / 4, np.pi * D**4 / 64
    for n, f in enumerate([m.frequency for m in bending(modal(rotor))][0::2][:3], 1):
        k = n * np.pi / L
        ref = k * k * np.sqrt(E * inertia / (RHO * area))
        if beam == "rayleigh":
            ref /= np.sqrt(1 + k * k * inertia / area)
        assert f == pytest.approx(ref, rel=5e-5)


def test_unknown_beam_theory():
    from symrotor.model import InputError, Rotor

    d = ss_shaft(4).to_dict()
    d["shaft"][0]["beam"] = "euler"
    with pytest.raises(InputError, match=r"shaft\[0\]\.beam: unknown beam theory 'euler'; expected one of"):
        Rotor.from_dict(d)


def test_modes_far_below_one_rad_s_are_found():
    """A 796 m shaft (the fuzzer's): its modes, ~2e-3 rad/s, all map next to 1 / (0 - SHIFT), where
    Arnoldi cannot separate them; the solver then shifts at 0 (no free motion). Against the
    simply supported Euler-Bernoulli closed form (pi / L)^2 sqrt(E I / rho A) (slender: Timoshenko
    adds ~1e-9)."""
    from symrotor.model import Rotor

    L, n, d, E, rho = 796.0, 400, 0.1016, 2.068e11, 7833.0
    rotor = Rotor.from_dict(
        {
            "materials": {"s": {"E": E, "rho": rho, "nu": 0.3}},
            "shaft": [{"length": L, "outer_diameter": [d, d], "material": "s", "n_elements": n}],
            "support": [{"node": 1, "dofs": ["v", "w", "phi"]}, {"node": n + 1, "dofs": ["v", "w"]}],
        }
    )
    w1 = modal(rotor, 0.0, 2).modes[0].frequency
    closed = (np.pi / L) ** 2 * np.sqrt(E * d**2 / 16 / rho)
    assert abs(w1 - closed) <= 1e-4 * closed


def test_reduced_response_of_modes_far_below_one_rad_s():
    """The reduced method on the 796 m shaft (its own Arnoldi, more than 400 states): the
    undamped step response at mid-span peaks at twice the static deflection L^3 / 48 E I (the
    first mode carries 98.5 % of it)."""
    from symrotor.model import Rotor
    from symrotor.transient import Load, response

    L, n, d, E = 796.0, 400, 0.1016, 2.068e11
    rotor = Rotor.from_dict(
        {
            "materials": {"s": {"E": E, "rho": 7833.0, "nu": 0.3}},
            "shaft": [{"length": L, "outer_diameter": [d, d], "material": "s", "n_elements": n}],
            "support": [{"node": 1, "dofs": ["v", "w", "phi"]}, {"node": n + 1, "dofs": ["v", "w"]}],
        }
    )
    res = response(rotor, [Load("step", n // 2 + 1, "v", 1.0)], 2000.0, 10.0, "reduced")
    static = L**3 / (48 * E * np.pi * d**4 / 64)
    assert abs(res.series(n // 2 + 1, "v").max() / static - 2.0) <= 0.02


def test_an_unresolved_pair_is_split_into_forward_and_backward_whirl():
    """An isotropic shaft at 1e-3 rad/s: each bending pair is split by 1e-8 of its frequency,
    below what the eigenvectors resolve, so any mix of the pair is an eigenvector. Mixed
    by a random unitary, every pair still comes out as one forward and one backward circular
    mode (|c-| / |c+| below 1e-6 on the forward one), and the frequencies are untouched."""
    from symrotor.analysis.modal import Eigen, modes_from_eigen, oscillating

    system = assemble_system(ss_shaft(n_elements=8)).at_speed(1e-3)
    eig = eigen(system, 1e-3, 8, left=False)
    first = modes_from_eigen(system, eig, 8)
    rng = np.random.default_rng(3)
    R = eig.R.copy()
    picked, mixes = oscillating(eig, 8), 0
    for i, j in zip(picked[:-1], picked[1:], strict=True):
        if abs(eig.lam[j] - eig.lam[i]) < 1e-7 * abs(eig.lam[i]):
            q, _ = np.linalg.qr(rng.normal(size=(2, 2)) + 1j * rng.normal(size=(2, 2)))
            R[:, [i, j]] = R[:, [i, j]] @ q
            mixes += 1
    assert mixes >= 3
    mixed = modes_from_eigen(system, Eigen(eig.lam, R, R, eig.rigid), 8)
    for modes in (first, mixed):
        lateral = [m for m in modes if m.whirl != "torsional"]
        assert sorted(m.whirl for m in lateral[:4]) == ["backward", "backward", "forward", "forward"]
        for m in lateral[:4]:
            v, w = m.shape.reshape(-1, 5)[:, 0], m.shape.reshape(-1, 5)[:, 1]
            fwd, bwd = np.linalg.norm(v + 1j * w), np.linalg.norm(v - 1j * w)
            assert min(fwd, bwd) <= 1e-6 * max(fwd, bwd)
    assert [m.frequency for m in mixed] == [m.frequency for m in first]
