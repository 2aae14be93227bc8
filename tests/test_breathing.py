"""Per-crack breathing laws: each crack its own law, frame and angle; the moment-driven law."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.analysis.static import static
from symrotor.assembly import assemble_system
from symrotor.model import Rotor
from symrotor.transient import Load, response
from symrotor.transient.varying_system import time_varying
from symrotor.verify import ss_shaft


def rel(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


def two_cracks(law2: str, frame2: str = "inertial", gravity=(0.0, 0.0)) -> Rotor:
    d = ss_shaft(10, speed=300.0).to_dict()
    d["gravity"] = list(gravity)
    d["crack"] = [
        {"x": 0.3, "depth": 0.4, "model": "open"},
        {"x": 0.8, "depth": 0.45, "angle": 30.0, "model": law2, "frame": frame2},
    ]
    return Rotor.from_dict(d)


def test_each_crack_keeps_its_own_law():
    """The first review found (open, cosine) and (open, switch) bit-identical: only the first
    crack's law was used. Each law must now act on its own crack."""
    loads = [Load("step", 6, "v", 1.0)]
    runs = {
        law: response(two_cracks(law, "rotating"), loads, 0.02, 5e-5, "full", watch=("lateral",)).series(6, "v")
        for law in ("open", "cosine", "switch", "moment")
    }
    laws = list(runs)
    for i in range(len(laws)):
        for j in range(i + 1, len(laws)):
            assert rel(runs[laws[i]], runs[laws[j]]) > 1e-3, (laws[i], laws[j])


def test_a_crack_that_does_not_breathe_or_turn_keeps_the_system_time_invariant():
    tv = time_varying(two_cracks("open"), 300.0)
    assert not tv.varying.any()
    rotor = two_cracks("open")
    M = assemble_system(rotor).reduced("M").toarray()
    np.testing.assert_allclose(tv.matrices(0.01)[0], M, rtol=0, atol=1e-12 * np.abs(M).max())


def test_moment_law_is_the_mayes_cosine_of_the_weight_moment():
    """Under its own weight (along -Y) the shaft bends with its lower side in tension: the
    moment-driven law must give f = (1 + cos theta) / 2 for a crack at angle theta, as Mayes's
    law for a weight-dominated rotor does (theta = 0: the crack on the lower side, open)."""
    d = ss_shaft(10).to_dict()
    d["gravity"] = [-9.81, 0.0]
    d["crack"] = [{"x": 0.62, "depth": 0.3, "model": "moment", "frame": "rotating"}]
    rotor = Rotor.from_dict(d)
    W = 100.0
    tv = time_varying(rotor, W)
    sag = static(rotor, [], crack_state="open").displacement.ravel()[tv.system.free]
    for theta in np.linspace(0.0, 2 * np.pi, 13):
        f = tv.open_fractions(theta / W, sag)[0]
        assert f == pytest.approx(0.5 * (1 + np.cos(theta)), abs=1e-9)
    d["crack"][0]["model"] = "switch"
    tv = time_varying(Rotor.from_dict(d), W)
    assert tv.open_fractions(0.0, sag)[0] == 1.0 and tv.open_fractions(np.pi / W, sag)[0] == 0.0


def test_breathing_is_the_laws_name_in_files_and_python():
    """`breathing = "cosine"` reads as `model = "cosine"`; both at once is a clear error."""
    import tomllib

    from symrotor.model import InputError, Rotor, dumps
    from symrotor.verify import ss_shaft

    d = ss_shaft(6).to_dict()
    d["crack"] = [{"x": 0.3, "depth": 0.3, "breathing": "cosine", "frame": "inertial"}]
    r = Rotor.from_dict(d)
    assert r.crack[0].breathing == "cosine"
    with pytest.warns(DeprecationWarning, match="Crack.breathing"):
        assert r.crack[0].model == "cosine"
    assert 'model = "cosine"' in dumps(r) and Rotor.from_dict(tomllib.loads(dumps(r))).crack == r.crack
    d["crack"][0]["model"] = "open"
    with pytest.raises(InputError, match=r"crack\[0\]\.breathing: give the breathing law once"):
        Rotor.from_dict(d)


def test_breathing_registry_laws_and_the_moment_law_gradient():
    """The registry is what the schema accepts; each law's fraction at known states; the moment
    law's closed-form gradient in the four rotations equals CasADi's differentiation of
    f = (1 + kn / |k|) / 2 written from the rotations directly."""
    import casadi as ca

    from symrotor.laws import breathing
    from symrotor.model.schema import BREATHING_LAWS

    assert BREATHING_LAWS == tuple(breathing.LAWS) == ("open", "cosine", "switch", "moment")
    th = np.array([0.0, np.pi, 0.3])
    kn, kt = np.array([1.0, -1.0, 0.0]), np.array([0.0, 0.0, 2.0])
    np.testing.assert_allclose(breathing.LAWS["cosine"].fraction(th, kn, kt), [1.0, 0.0, 0.5 * (1 + np.cos(0.3))])
    np.testing.assert_array_equal(breathing.LAWS["switch"].fraction(th, kn, kt), [1.0, 0.0, 0.0])
    np.testing.assert_allclose(breathing.LAWS["moment"].fraction(th, kn, kt), [1.0, 0.0, 0.5])
    assert breathing.LAWS["moment"].fraction(np.zeros(1), np.zeros(1), np.zeros(1))[0] == 1.0  # unbent: open
    assert [law.response_driven for law in breathing.LAWS.values()] == [False, False, True, True]

    t, q = ca.SX.sym("t"), ca.SX.sym("q", 4)
    dy, dz = q[1] - q[0], q[3] - q[2]
    f = 0.5 * (1 + (ca.cos(t) * dy - ca.sin(t) * dz) / ca.sqrt(dy * dy + dz * dz))
    ad = ca.Function("g", [t, q], [ca.gradient(f, q)])
    rng = np.random.default_rng(3)
    moment = breathing.LAWS["moment"]
    for _ in range(20):
        theta, rot = rng.uniform(-np.pi, np.pi), rng.normal(size=4)
        a, b = breathing.curvatures(np.array(theta), rot)
        assert a * a + b * b == pytest.approx((rot[1] - rot[0]) ** 2 + (rot[3] - rot[2]) ** 2)
        gn, gt = moment.gradient(theta, a, b)
        dkn, dkt = breathing.curvature_jacobians(np.array(theta))
        np.testing.assert_allclose(gn * dkn + gt * dkt, np.asarray(ad(theta, rot)).ravel(), rtol=1e-12, atol=1e-14)


def test_a_run_stepped_one_step_at_a_time_shows_its_progress_on_a_terminal(monkeypatch):
    """Response-driven breathing steps in Python, sample by sample: on a terminal a bar with
    its ETA appears once the run has lasted BAR_DELAY (here 0), and off a terminal nothing."""
    import io

    import symrotor.progress as progress
    from symrotor.transient import response
    from symrotor.verify import ss_shaft

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    d = ss_shaft(6).to_dict()
    d["gravity"] = [-9.81, 0.0]
    d["crack"] = [{"x": 0.3, "depth": 0.3, "model": "switch", "frame": "rotating"}]
    d["speed"] = 100.0
    rotor = Rotor.from_dict(d)
    monkeypatch.setattr(progress, "BAR_DELAY", 0.0)
    for tty, shown in ((Terminal(), True), (io.StringIO(), False)):
        monkeypatch.setattr("sys.stderr", tty)
        response(rotor, [], 0.02, 1e-3, "full", start="static", tol=1e-2, watch=("lateral",))
        assert ("stepping" in tty.getvalue() and "sample" in tty.getvalue()) is shown, tty.getvalue()[-300:]
