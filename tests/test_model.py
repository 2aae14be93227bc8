"""Rotor files: load, validate, round trip; discretization of tapers and cracks."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.model import InputError, Rotor, discretize, dumps, load_rotor
from tests.conftest import EXAMPLES


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_examples_round_trip(path, tmp_path):
    rotor = load_rotor(path)
    out = tmp_path / "again.toml"
    out.write_text(dumps(rotor))
    again = load_rotor(out)
    assert again == rotor
    assert Rotor.from_dict(rotor.to_dict()) == rotor


def test_nelson_mcvaugh_geometry(example):
    r = example("ex53_nelson_mcvaugh_uncracked.toml")
    assert r.n_elements == 18 and 5 * r.n_nodes == 95
    assert r.bearing[0].kyz == -8.756e6 and r.bearing[0].cyy == 1.752e3


def test_taper_is_split_linearly(example):
    d = discretize(example("ex52_cantilever_cracked.toml"))
    assert d.n_elements == 11
    np.testing.assert_allclose(d.outer[:, 0], 0.25 - 0.125 * np.arange(11) / 11)
    np.testing.assert_allclose(d.outer[:, 1], 0.25 - 0.125 * np.arange(1, 12) / 11)


def test_crack_is_placed_in_its_element(example):
    r = example("ex52_cantilever_cracked.toml")
    d = discretize(r)
    (e,) = d.crack_element
    assert e == 3  # x = 0.3 m lies in element 4 (nodes at k/11 m)
    assert d.params[e, 9] == pytest.approx((0.3 - 3 / 11) / (1 / 11))
    from symrotor.laws.compliance import crack_compliance

    D = d.diameter_at(0.3)
    assert D == pytest.approx(0.25 - 0.125 * 0.3)
    assert d.crack_c[0] == pytest.approx(crack_compliance(0.5, D, 2.068e11, 0.3))


BAD = {
    "unknown key": (
        {
            "speed": 1,
            "materials": {"s": {"E": 1e11, "rho": 7800, "nu": 0.3}},
            "shaft": [{"length": 1, "outer_diameter": [0.1, 0.1], "material": "s", "n_element": 2}],
        },
        "shaft[0].n_element: unknown key (did you mean 'n_elements'?)",
    ),
}


def test_unknown_key_suggests_closest():
    d, msg = BAD["unknown key"]
    with pytest.raises(InputError) as exc:
        Rotor.from_dict(d, "r.toml")
    assert str(exc.value) == "r.toml: " + msg
