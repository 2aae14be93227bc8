"""Error-controlled complex modal reduction, against the exact full-order solution (expm of
the state matrix at the samples: an independent solver of the same model)."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.model import InputError, load_rotor
from symrotor.transient import Load, response
from tests.conftest import EXAMPLES

NM = EXAMPLES / "ex53_nelson_mcvaugh_cracked.toml"
CANTILEVER = EXAMPLES / "ex52_cantilever_cracked.toml"


def rel(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def lateral_error(red, full) -> float:
    """Relative L2 error of v and w over every node, as the estimate watches them."""
    a, b = red.displacement[:, :, :2], full.displacement[:, :, :2]
    return rel(a, b)


@pytest.mark.parametrize("tol", [0.01, 0.001])
def test_reduced_meets_its_tolerance_with_fewer_coordinates(example, tol):
    rotor = example(NM.name)
    loads = [Load("step", 13, "v", 1.0)]
    full = response(rotor, loads, 0.02, 1e-5, "full")
    red = response(rotor, loads, 0.02, 1e-5, "reduced", tol=tol)
    n_states = 2 * int(np.count_nonzero(np.abs(full.displacement).max(axis=0)))
    assert red.coordinates_kept < 0.5 * n_states  # a reduction, not the full basis
    assert red.notes["error_estimate"] <= tol
    assert lateral_error(red, full) <= tol
    assert rel(red.series(13, "v"), full.series(13, "v")) <= tol


def test_estimate_tracks_the_true_error_of_a_fixed_basis(example):
    """With `modes` fixed the estimate is reported, not met; it must be of the size of the
    true error (within a factor 10 either way), so it can be trusted to stop the widening."""
    rotor = example(CANTILEVER.name)
    loads = [Load("step", 5, "v", 1.0)]
    full = response(rotor, loads, 0.05, 2e-5, "full")
    for n in (8, 12):
        red = response(rotor, loads, 0.05, 2e-5, "reduced", n_coordinates=n)
        true, est = lateral_error(red, full), red.notes["error_estimate"]
        assert true / 10 <= est <= 10 * true, (n, true, est)


def test_harmonic_band_is_kept_and_static_correction_helps(example):
    rotor = example(CANTILEVER.name)
    loads = [Load("harmonic", 5, "v", 1.0, 3000.0)]
    full = response(rotor, loads, 0.05, 2e-5, "full")
    red = response(rotor, loads, 0.05, 2e-5, "reduced")
    plain = response(rotor, loads, 0.05, 2e-5, "reduced", n_coordinates=red.coordinates_kept, correction=False)
    assert lateral_error(red, full) <= 0.01
    assert lateral_error(red, full) < lateral_error(plain, full)


def test_impulse_widens_to_what_it_needs(example):
    """An impulse on the discrete model excites mesh-scale modes (a local initial velocity):
    the widening keeps going until the estimate is met, here to the whole basis."""
    rotor = example(CANTILEVER.name)
    loads = [Load("impulse", 5, "v", 1.0)]
    full = response(rotor, loads, 0.05, 2e-5, "full")
    red = response(rotor, loads, 0.05, 2e-5, "reduced")
    assert lateral_error(red, full) <= 0.01


def test_estimate_times_are_stratified():
    from symrotor.transient.basis_control import estimate_times

    idx = estimate_times(100_000, 500)
    assert len(idx) == 500 and np.all(np.diff(idx) > 0) and idx[-1] < 100_000
    assert np.all(idx // 200 == np.arange(500))  # one sample in each stratum
    assert np.array_equal(estimate_times(800, 500), np.arange(800))  # short runs: every sample


def test_a_sample_that_misses_the_transient_is_caught(example, monkeypatch):
    """The widening compares bases on a sample of the times; when the full-length estimate of
    the basis chosen exceeds the tolerance (here: a sample of the first time only, where
    the rotor is still at rest, so that without the static correction every basis looks
    converged) the widening goes on with every sample."""
    import symrotor.transient.basis_control as bc

    rotor = example(CANTILEVER.name)
    loads = [Load("step", 5, "v", 1.0)]
    full = response(rotor, loads, 0.05, 2e-5, "full")
    monkeypatch.setattr(bc, "estimate_times", lambda n: np.arange(1))
    starts = []
    run = bc.Reduction.run
    monkeypatch.setattr(bc.Reduction, "run", lambda self, *a, **k: starts.append(k.get("start")) or run(self, *a, **k))
    red = response(rotor, loads, 0.05, 2e-5, "reduced", correction=False)
    assert len(starts) == 2 and starts[1] is not None  # the second run, on every sample
    assert red.notes["error_estimate"] <= 0.01 and lateral_error(red, full) <= 0.01


@pytest.mark.parametrize("tol", [0.0, 0.5, -1.0, float("nan")])
def test_bad_tolerance(example, tol):
    with pytest.raises(InputError, match="tol"):
        response(example(NM.name), [Load("step", 13, "v", 1.0)], 0.01, 1e-5, "reduced", tol=tol)


def test_cli_reports_the_estimate(tmp_path):
    import json
    import subprocess
    import sys

    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "symrotor.cli",
            "response",
            str(NM),
            "--force",
            "step:13:v:1",
            "--t-end",
            "0.01",
            "--dt",
            "1e-5",
            "--method",
            "reduced",
            "--tol",
            "0.02",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    doc = json.loads(p.stdout)
    assert doc["error_estimate"] <= 0.02 and doc["tol"] == 0.02 and doc["static_correction"] is True
    assert doc["watched"] == ["lateral"]


def test_conjugate_pairs_are_evaluated_once_with_the_same_result():
    """modal_response sums each conjugate pair as twice one member's real part: equal to the
    plain sum over every kept mode (computed here directly), unpaired modes included."""
    from symrotor.analysis.modal import eigen
    from symrotor.assembly import assemble_system
    from symrotor.transient.reduce import ModalBasis, conjugate_weights, modal_response, select

    system = assemble_system(load_rotor(EXAMPLES / "ex53_nelson_mcvaugh_unbalance.toml"))
    eig = eigen(system, 2000.0, 10)
    n = 2 * len(system.free)
    rng = np.random.default_rng(3)
    fc, fh, q0 = (
        rng.standard_normal(n),
        [(rng.standard_normal(n) + 1j * rng.standard_normal(n), 900.0)],
        rng.standard_normal(n),
    )
    t = np.linspace(0.0, 0.01, 101)
    full = select(eig, indices=list(range(12)))
    split = ModalBasis(full.lam[:-1], full.R[:, :-1], full.L[:, :-1])  # the last pair cut in half
    for basis in (full, split):
        w = conjugate_weights(basis.lam)
        assert w.sum() == basis.size
        lam, u0 = basis.lam, basis.reduce_vector(q0)
        gc = basis.reduce_vector(fc)
        g = [(basis.reduce_vector(f) / 2, basis.reduce_vector(np.conj(f)) / 2, om) for f, om in fh]
        U = np.exp(np.outer(t, lam)) * (u0 + gc / lam) - gc / lam
        for gp, gm, om in g:
            cp, cm = gp / (1j * om - lam), gm / (-1j * om - lam)
            U += (np.exp(1j * om * t)[:, None] - np.exp(np.outer(t, lam))) * cp + (
                np.exp(-1j * om * t)[:, None] - np.exp(np.outer(t, lam))
            ) * cm
        want = np.real(U @ basis.R.T)
        got = modal_response(basis, fc, fh, u0, t)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-10 * np.abs(want).max())


def test_real_modal_coordinates_give_the_complex_run():
    """The batched time-varying modal steps in real coordinates (each conjugate pair as its real
    and imaginary part) reproduce the complex coordinates' run to round-off."""
    from symrotor.analysis.modal import eigen
    from symrotor.analysis.state import pencil
    from symrotor.model import Rotor
    from symrotor.transient import integrate
    from symrotor.transient.crack_models import time_varying
    from symrotor.transient.forcing import build_forcing
    from symrotor.transient.reduce import real_coordinates, select
    from symrotor.verify import ss_shaft

    d = ss_shaft(8).to_dict()
    d["crack"] = [{"x": 0.5, "depth": 0.3, "frame": "rotating", "model": "cosine"}]
    d["speed"], d["gravity"] = 300.0, [-9.81, 0.0]
    rotor = Rotor.from_dict(d)
    tv = time_varying(rotor, 300.0)
    forcing = build_forcing(tv.system, [], rotor)
    eig = eigen(tv.system, 300.0, left=True)
    basis = select(eig, 12)
    n = len(tv.system.free)
    Q, Qi = real_coordinates(basis.lam)
    assert np.allclose(Q @ Qi, np.eye(len(Q))) and np.allclose(np.imag(basis.R @ Q), 0)
    t = np.linspace(0.0, 0.02, 201)
    u0 = basis.L.T @ (pencil(*tv.mean)[0] @ np.zeros(2 * n))
    proj = integrate.Projected.of(tv, basis.lam, basis.R, basis.L)
    h = float(t[1] - t[0])
    Le = basis.L[n:]
    complex_run = np.real(integrate._batched_modal_steps(tv, Le, proj, forcing, t, 1, h, u0) @ basis.R.T)
    real_run = integrate.reduced_time_varying(tv, basis, forcing, t, u0, 1)
    np.testing.assert_allclose(real_run, complex_run, rtol=0, atol=1e-10 * np.abs(complex_run).max())


def test_step_doubling_checks_against_twice_the_step_first():
    """Gauss-Legendre steps of u' = i w u (exact u = e^{i w t}): the run at twice the step on
    every other sample bounds the error of the run returned; run(2) is made only when that check
    fails, and then the doubling goes on as before."""
    from symrotor.transient import integrate

    w, t = 2000.0, np.linspace(0.0, 0.01, 101)
    exact = np.exp(1j * w * t)[:, None]

    def gl(ts, m):  # 2-stage Gauss-Legendre: amplification (2,2) Pade of e^{i w h}
        h = (ts[1] - ts[0]) / m
        z = 1j * w * h
        amp = ((1 + z / 2 + z * z / 12) / (1 - z / 2 + z * z / 12)) ** m
        return (amp ** np.arange(len(ts)))[:, None]

    calls = []

    def run(m):
        calls.append(m)
        return gl(t, m)

    change = lambda a, b: float(np.linalg.norm(a - b) / np.linalg.norm(b))  # noqa: E731
    coarse = lambda: (gl(t[::2], 1), slice(None, None, 2))  # noqa: E731
    e, m, est = integrate.doubled(run, change, 1e-2, 8, coarse)
    assert (m, calls) == (1, [1]) and est <= 1e-2
    assert change(e, exact) < est  # the estimate bounds the returned run
    calls.clear()
    e, m, est = integrate.doubled(run, change, 1e-6, 8, coarse)
    assert calls == [1, 2, 4, 8] and m == 8 and change(e, exact) < est <= 1e-6
