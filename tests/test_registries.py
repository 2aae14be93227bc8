"""The registries are the extension points: a law added to one registers everywhere."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.laws import breathing, compliance
from symrotor.model import InputError, Rotor
from symrotor.verify import ss_shaft


def _cracked(**crack) -> dict:
    d = ss_shaft(8).to_dict()
    d["crack"] = [{"x": 0.45, "depth": 0.3, **crack}]
    return d


def test_a_registered_compliance_law_is_used_by_discretization(monkeypatch):
    """A law registered in compliance.LAWS (here twice Papadopoulos-Dimarogonas, deeper range)
    is accepted by the rotor file, bounds its depths and sets the crack's flexibility."""
    from symrotor.model import discretize

    pd = compliance.LAWS[compliance.DEFAULT_LAW]
    doubled = compliance.CrackLaw(
        "doubled", lambda a: 2 * pd.compliance(a), lambda a: 2 * pd.derivative(a), 0.4, "test", "test range"
    )
    monkeypatch.setitem(compliance.LAWS, "doubled", doubled)
    base = discretize(Rotor.from_dict(_cracked()))
    twice = discretize(Rotor.from_dict(_cracked(compliance="doubled")))
    assert twice.crack_c[0] == pytest.approx(2 * base.crack_c[0], rel=1e-14)
    with pytest.raises(InputError, match=r"crack\[0\]\.depth: a/D = 0.45 is beyond 0.4, the doubled law"):
        Rotor.from_dict(_cracked(compliance="doubled", depth=0.45))
    with pytest.raises(InputError, match=r"crack\[0\]\.compliance: unknown compliance law 'tada'"):
        Rotor.from_dict(_cracked(compliance="tada"))


def test_a_registered_breathing_law_drives_the_time_varying_system(monkeypatch):
    """A new angle-driven law (closed half the turn) flows through the crack models: its open
    fractions are the weights of the crack's stiffness change."""
    from symrotor.transient.varying_system import time_varying

    half = breathing.BreathingLaw("half", "angle", lambda th, kn, kt: (np.cos(th) > 0).astype(float), None, "test")
    monkeypatch.setitem(breathing.LAWS, "half", half)
    monkeypatch.setattr("symrotor.model.schema.BREATHING_LAWS", tuple(breathing.LAWS))
    tv = time_varying(Rotor.from_dict(_cracked(model="half", frame="rotating", angle=0.0)), 100.0)
    quarter = np.pi / 2 / 100.0  # s per quarter turn
    t = np.array([0.5, 1.5, 2.5, 3.5]) * quarter
    w = tv.weights_many(t)
    k = tv.cracks[0]
    np.testing.assert_array_equal(w[:, 2, k.dK.start], [1.0, 0.0, 0.0, 1.0])
    assert tv.varying[2, k.dK].all() and not tv.state_dependent
