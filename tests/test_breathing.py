"""Per-crack breathing laws: each crack its own law, frame and angle; the moment-driven law."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.analysis.static import static
from symrotor.assembly import assemble_system
from symrotor.model import Rotor
from symrotor.transient import Load, response
from symrotor.transient.crack_models import time_varying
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
        law: response(two_cracks(law, "rotating"), loads, 0.02, 5e-5, "full").series(6, "v")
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
    sag = static(rotor, []).displacement.ravel()[tv.system.free]
    for theta in np.linspace(0.0, 2 * np.pi, 13):
        f = tv.open_fractions(theta / W, sag)[0]
        assert f == pytest.approx(0.5 * (1 + np.cos(theta)), abs=1e-9)
    d["crack"][0]["model"] = "switch"
    tv = time_varying(Rotor.from_dict(d), W)
    assert tv.open_fractions(0.0, sag)[0] == 1.0 and tv.open_fractions(np.pi / W, sag)[0] == 0.0


def test_breathing_is_the_laws_name_in_files_and_python():
    """`breathing = "cosine"` reads as `model = "cosine"`; both at once is a clear error."""
    from symrotor.model import InputError, Rotor
    from symrotor.verify import ss_shaft

    d = ss_shaft(6).to_dict()
    d["crack"] = [{"x": 0.3, "depth": 0.3, "breathing": "cosine"}]
    r = Rotor.from_dict(d)
    assert r.crack[0].model == r.crack[0].breathing == "cosine"
    d["crack"][0]["model"] = "open"
    with pytest.raises(InputError, match=r"crack\[0\]\.breathing: give the breathing law once"):
        Rotor.from_dict(d)
