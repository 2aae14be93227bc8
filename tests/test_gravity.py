"""Gravity: the consistent weight of shaft and disks, against closed-form Timoshenko sag."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.analysis.static import static
from symrotor.kernels import shear_coefficient
from symrotor.model import InputError, Rotor
from symrotor.transient import response

E, NU, RHO, L, D, G0 = 2.068e11, 0.3, 7833.0, 1.27, 0.1016, 9.81
GS = E / (2 * (1 + NU))
AREA, INERTIA = np.pi * D**2 / 4, np.pi * D**4 / 64
KAPPA = float(shear_coefficient(NU, D))


def ss(n: int, gravity, disk_mass: float = 0.0) -> Rotor:
    d = {
        "speed": 0.0,
        "gravity": list(gravity),
        "materials": {"steel": {"E": E, "rho": RHO, "nu": NU}},
        "shaft": [{"length": L, "outer_diameter": [D, D], "material": "steel", "n_elements": n}],
        "support": [{"node": 1, "dofs": ["v", "w", "phi"]}, {"node": n + 1, "dofs": ["v", "w"]}],
    }
    if disk_mass:
        d["disk"] = [{"node": n // 2 + 1, "mass": disk_mass, "Ip": 0.0, "Id": 0.0}]
    return Rotor.from_dict(d)


def midspan_sag(q: float, P: float) -> float:
    """Simply supported Timoshenko beam: uniform load q [N/m] and a midspan load P [N]."""
    bending = 5 * q * L**4 / (384 * E * INERTIA) + P * L**3 / (48 * E * INERTIA)
    shear = q * L**2 / (8 * KAPPA * GS * AREA) + P * L / (4 * KAPPA * GS * AREA)
    return bending + shear


@pytest.mark.parametrize("n", [4, 10])
def test_self_weight_and_disk_sag_match_the_closed_form(n):
    q = RHO * AREA * G0
    res = static(ss(n, (-G0, 0.0), disk_mass=25.0), [])
    mid = res.displacement[n // 2, 0]
    assert mid == pytest.approx(-midspan_sag(q, 25.0 * G0), rel=1e-9)  # exact at the nodes
    assert np.abs(res.displacement[:, 1]).max() == 0.0


def test_gravity_in_w_and_the_step_response_oscillates_about_the_sag():
    r = ss(8, (0.0, -G0))
    sag = static(r, []).displacement[4, 1]
    res = response(r, [], 0.2, 5e-5, "full")
    w = res.series(5, "w")
    assert w.mean() == pytest.approx(sag, rel=0.02) and w.min() == pytest.approx(2 * sag, rel=0.02)


@pytest.mark.parametrize(
    "value,problem", [([9.81], "2 numbers"), ("down", "2 numbers"), ([1e9, 0.0], "physical range")]
)
def test_bad_gravity(value, problem):
    d = ss(4, (0.0, 0.0)).to_dict()
    d["gravity"] = value
    with pytest.raises(InputError, match=problem):
        Rotor.from_dict(d)


def test_gravity_round_trips():
    r = ss(4, (-G0, 0.5))
    assert Rotor.from_dict(r.to_dict()).gravity == (-G0, 0.5)


def test_point_mass_sag_and_round_trip():
    """A [[mass]] at mid-span weighs like a disk: P L^3 / 48 EI + P L / 4 kGA on top of the shaft."""
    d = ss(10, (-G0, 0.0)).to_dict()
    d["mass"] = [{"node": 6, "mass": 25.0, "Id": 0.01}]
    r = Rotor.from_dict(d)
    assert Rotor.from_dict(r.to_dict()).mass == r.mass
    mid = static(r, []).displacement[5, 0]
    assert mid == pytest.approx(-midspan_sag(RHO * AREA * G0, 25.0 * G0), rel=1e-9)
    d["mass"][0]["node"] = 99
    with pytest.raises(InputError, match=r"mass\[0\]\.node"):
        Rotor.from_dict(d)


def test_point_mass_is_a_disk_without_gyroscopics():
    from symrotor.analysis.modal import modal

    d = ss(10, (0.0, 0.0)).to_dict()
    d["speed"] = 500.0
    d["mass"] = [{"node": 4, "mass": 5.0, "Ip": 0.3, "Id": 0.2}]
    with_mass = modal(Rotor.from_dict(d)).frequencies[:6]
    del d["mass"]
    d["disk"] = [{"node": 4, "mass": 5.0, "Ip": 0.3, "Id": 0.2}]
    with_disk = modal(Rotor.from_dict(d)).frequencies[:6]
    d["disk"][0]["Ip"] = 0.0
    no_spin = [m for m in modal(Rotor.from_dict(d)).modes if m.whirl != "torsional"]
    assert not np.allclose(with_mass, with_disk, rtol=1e-6)  # the disk's Ip splits its whirl
    mass_bending = [
        m.frequency
        for m in modal(
            Rotor.from_dict({**d, "disk": [], "mass": [{"node": 4, "mass": 5.0, "Ip": 0.3, "Id": 0.2}]})
        ).modes
        if m.whirl != "torsional"
    ][:4]
    np.testing.assert_allclose(mass_bending, [m.frequency for m in no_spin][:4], rtol=1e-9)
