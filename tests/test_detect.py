"""Crack sensitivities (exact vs finite differences) and identification from frequencies."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from symrotor.analysis.modal import modal
from symrotor.detect.identify import identify, synthetic
from symrotor.detect.sensitivity import sensitivity
from symrotor.errors import InputError
from symrotor.laws.compliance import dimensionless_compliance
from symrotor.laws.compliance import dimensionless_compliance_derivative as dcompliance_ddepth
from symrotor.model import Crack
from tests.conftest import EXAMPLES, run_cli


def test_compliance_derivative_vs_finite_difference():
    for d in (0.1, 0.3, 0.45):
        h = 1e-6
        fd = (dimensionless_compliance(d + h) - dimensionless_compliance(d - h)) / (2 * h)
        assert dcompliance_ddepth(d) == pytest.approx(fd, rel=1e-6)


@pytest.mark.parametrize(
    "name,speed,angle",
    [("ex52_cantilever_cracked.toml", 3000.0, 20.0), ("ex53_nelson_mcvaugh_cracked.toml", 2000.0, 35.0)],
)
def test_frequency_sensitivities_vs_finite_differences(example, name, speed, angle):
    r = example(name)
    r = r.with_cracks((replace(r.crack[0], depth=0.4, angle=angle),))
    s = sensitivity(r, speed, 4)

    def f(rr):
        return modal(rr, speed, 4).frequencies[:4]

    c = r.crack[0]
    for j, (key, h) in enumerate((("x", 1e-6), ("depth", 1e-6), ("angle", 1e-3))):
        up = r.with_cracks((replace(c, **{key: getattr(c, key) + h}),))
        dn = r.with_cracks((replace(c, **{key: getattr(c, key) - h}),))
        fd = (f(up) - f(dn)) / (2 * h)
        # eigenvalue round-off (~1e-12 relative) divided by the step bounds the FD noise
        atol = 2e-4 * np.abs(s.derivative[:, j]).max() + 1e-12 * np.abs(s.frequencies).max() / h
        np.testing.assert_allclose(s.derivative[:, j], fd, rtol=0, atol=atol)


# the default run's twin: test_sweep_and_identify_use_the_rotor_s_compliance_law recovers a
# crack from the same six noisy frequencies (through another registered law), closer
@pytest.mark.slow
def test_identify_recovers_a_crack_from_noisy_frequencies(example):
    rotor = example("ex52_cantilever_uncracked.toml")
    true = Crack(0.42, 0.35)
    meas = synthetic(rotor, true, [0.0, 3000.0], 6, noise=1e-4, seed=1)
    res = identify(rotor, meas, noise=1e-4, n_starts=3)
    assert res.crack is not None and res.identifiable
    assert abs(res.crack["x"] - true.x) < 0.02 * rotor.length
    assert abs(res.crack["depth"] - true.depth) < 0.03
    assert res.uncertainty["x"] < 0.02 and res.uncertainty["depth"] < 0.03


@pytest.mark.slow  # 7-15 s of IPOPT starts; the clipping's fast twin: test_a_point_the_model_refuses_...
def test_a_crack_at_the_deepest_the_law_allows_is_found_without_refusals(example, capfd):
    """IPOPT relaxes its bounds by 1e-8 and evaluates there: with the truth at the compliance
    law's greatest depth it asked for a/D = 0.5 + 5e-9, which the model refuses, and CasADi
    printed the refusal's traceback at every such step. The parameters are clipped to the bounds."""
    from symrotor.detect.identify import synthetic_response
    from symrotor.laws.compliance import MAX_DEPTH
    from symrotor.transient import parse_load

    rotor = example("ex52_ss_uncracked.toml")
    loads = [parse_load("step:5:v:1000", rotor)]
    true = Crack(0.3, MAX_DEPTH, 0.0)
    channels = [(4, "v"), (4, "w"), (9, "v"), (9, "w")]
    meas = synthetic_response(rotor, true, loads, channels, 0.004, 2e-5, noise=0.01, seed=0)
    res = identify(rotor, meas, noise=0.01, n_starts=3)  # the third start went to the bound
    err = capfd.readouterr().err
    assert "Traceback" not in err and "eval_f failed" not in err, err[:400]
    assert abs(res.crack["x"] - true.x) < 0.01 * rotor.length
    assert abs(res.crack["depth"] - MAX_DEPTH) < 1e-3 and res.crack["depth"] <= MAX_DEPTH


def test_a_point_the_model_refuses_is_stepped_back_from_or_reported(example, capfd, monkeypatch):
    """A refusal (InputError) inside IPOPT's evaluations: NaN there, so IPOPT steps back, and
    no traceback; refused at the start too, the refusal itself is the error."""
    import symrotor.detect.identify as idf
    from symrotor.model import InputError

    rotor = example("ex52_cantilever_uncracked.toml")
    meas = synthetic(rotor, Crack(0.42, 0.35), [0.0, 3000.0], 6, noise=1e-4, seed=1)
    real = idf.FrequencyFit.residual_and_jacobian
    calls, refused = [], {2}  # IPOPT's evaluations: the start, then its first trial point

    def refusing(self, p):
        calls.append(p)
        if refused == "all" or len(calls) in refused:
            raise InputError("<test>", "crack", f"{p} refused")
        return real(self, p)

    monkeypatch.setattr(idf.FrequencyFit, "residual_and_jacobian", refusing)
    res = identify(rotor, meas, noise=1e-4, n_starts=3)
    assert len(calls) > 3 and abs(res.crack["depth"] - 0.35) < 0.03 and abs(res.crack["x"] - 0.42) < 0.02
    refused = "all"  # the start included
    with pytest.raises(InputError, match="refused"):
        identify(rotor, meas, noise=1e-4, n_starts=1)
    err = capfd.readouterr().err
    assert "Traceback" not in err and "eval_f failed" not in err, err[:400]


def test_no_crack_is_reported_as_none(example, tmp_path):
    rotor = example("ex52_cantilever_uncracked.toml")
    vals = [modal(rotor, 3000.0, 6).frequencies[:6] * (1 + 2e-5 * np.random.default_rng(3).standard_normal(6))]
    f = tmp_path / "m.json"
    f.write_text(json.dumps({"frequencies": [{"speed": 3000.0, "values": sorted(vals[0].tolist())}]}))
    p = run_cli("identify", str(EXAMPLES / "ex52_cantilever_uncracked.toml"), "--measured", str(f), "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["crack"] is None and d["identifiable"]


def test_sensitivity_cli_json():
    p = run_cli("sensitivity", str(EXAMPLES / "ex53_nelson_mcvaugh_cracked.toml"), "--modes", "3", "--json")
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert len(d["modes"]) == 3 and set(d["modes"][0]["d_frequency"]) == {"x", "depth", "angle"}


def test_symmetric_rotor_reports_the_mirror_ambiguity(example):
    """A uniform simply supported shaft: x and L - x give the same frequencies."""
    rotor = example("ex51_uniform_ss.toml")
    L = rotor.length
    meas = synthetic(rotor, Crack(0.3 * L, 0.4), [0.0], 6, noise=1e-5, seed=4)
    res = identify(rotor, meas, noise=1e-5, n_starts=4)
    assert res.crack is not None and not res.identifiable
    assert not res.observable["x"] and res.observable["depth"]
    assert min(abs(res.crack["x"] - 0.3 * L), abs(res.crack["x"] - 0.7 * L)) < 0.02 * L
    assert abs(res.crack["depth"] - 0.4) < 0.03
    mirrors = {round(s["x"] / L, 2) for s in res.starts if s["rms"] < 2 * max(res.residual, 1e-5)}
    assert mirrors >= {0.3, 0.7}


@pytest.fixture
def second_law(monkeypatch):
    """A second compliance law registered for the test: half the default's flexibility, defined
    to a/D = 0.4 only."""
    from symrotor.laws import compliance as C

    law = C.CrackLaw(
        "half-test",
        lambda d: 0.5 * C.LAWS[C.DEFAULT_LAW].compliance(d),
        lambda d: 0.5 * C.LAWS[C.DEFAULT_LAW].derivative(d),
        0.4,
        "a test law",
    )
    monkeypatch.setitem(C.LAWS, law.name, law)
    return law.name


def test_sweep_and_identify_use_the_rotor_s_compliance_law(example, second_law):
    """With a second law registered, the sweep's frequencies are the direct modal solution of
    a crack of that law (not the default's), its depths are bounded by that law's range, and
    identification recovers a crack of that law, which the default law would place elsewhere."""
    from symrotor.detect.sweep import sweep

    base = example("ex52_cantilever_uncracked.toml")
    rotor = replace(base, crack=(Crack(0.5, 0.2, compliance=second_law),))
    xs, ds = np.array([0.3, 0.6]), np.array([0.25, 0.35])
    res = sweep(rotor, xs, ds, 3000.0, 4, progress=False, in_process=True)
    for k in range(len(res.x)):
        ours = modal(base.with_cracks((Crack(res.x[k], res.depth[k], compliance=second_law),)), 3000.0, 4)
        default = modal(base.with_cracks((Crack(res.x[k], res.depth[k]),)), 3000.0, 4)
        np.testing.assert_allclose(res.frequencies[k], ours.frequencies[:4], rtol=1e-10)
        assert np.abs(res.frequencies[k] / default.frequencies[:4] - 1).max() > 1e-4
    with pytest.raises(InputError, match="half-test law's range"):
        sweep(rotor, xs, np.array([0.45]), 3000.0, 4, progress=False, in_process=True)
    true = Crack(0.42, 0.35, compliance=second_law)
    meas = synthetic(base, true, [0.0, 3000.0], 6, noise=1e-5, seed=1)
    found = identify(rotor, meas, noise=1e-5, n_starts=3)
    assert abs(found.crack["x"] - true.x) < 0.01 * base.length
    assert abs(found.crack["depth"] - true.depth) < 0.01
    plain = identify(base, meas, noise=1e-5, n_starts=3)  # the default law: a shallower crack
    assert plain.crack["depth"] < true.depth - 0.02


def test_frequency_sensitivities_from_the_cracked_element_alone_equal_the_whole_pencil(example):
    """d lambda = -l^T (lambda dA + dB) r formed on the cracked element's DOFs only equals the
    product with the whole dense derivative pencil (`state_derivatives`) on the same lowest six
    eigenpairs to 1e-12."""
    from symrotor.analysis.modal import eigen, oscillating
    from symrotor.detect.sensitivity import global_derivatives, state_derivatives

    r = example("ex53_nelson_mcvaugh_cracked.toml")
    s = sensitivity(r, 2000.0, 6)
    system, dmat = global_derivatives(r)
    eig = eigen(system, 2000.0, 6, left=True)
    keep = oscillating(eig, 6)
    for j in range(3):
        dA, dB = state_derivatives(dmat, j, 2000.0)
        whole = [np.imag(-(eig.L[:, i] @ ((eig.lam[i] * dA + dB) @ eig.R[:, i]))) for i in keep]
        np.testing.assert_allclose(s.derivative[:, j], whole, rtol=1e-12, atol=1e-12 * np.abs(whole).max())
