"""Static deflection against closed forms; unheld rotors get a clear error."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.analysis.static import FreeMotionError, static
from symrotor.kernels import shear_coefficient
from symrotor.laws.compliance import crack_compliance
from symrotor.model import Rotor

E, NU, RHO = 2.068e11, 0.3, 7833.0
G = E / (2 * (1 + NU))


def cantilever(n_el: int, crack: dict | None, length=0.9, d=0.04):
    d_ = {
        "materials": {"steel": {"E": E, "rho": RHO, "nu": NU}},
        "shaft": [{"length": length, "outer_diameter": [d, d], "material": "steel", "n_elements": n_el}],
        "support": [{"node": 1, "dofs": ["v", "w", "beta", "gamma", "phi"]}],
    }
    if crack:
        d_["crack"] = [crack]
    return Rotor.from_dict(d_)


@pytest.mark.parametrize(
    "n_el,xc,depth,angle", [(1, 0.35, 0.3, 0.0), (5, 0.35, 0.5, 0.0), (9, 0.2, 0.2, 90.0), (7, 0.61, 0.45, 0.0)]
)
def test_cracked_cantilever_closed_form(n_el, xc, depth, angle):
    L, d, P = 0.9, 0.04, 250.0
    r = cantilever(n_el, {"x": xc, "depth": depth, "angle": angle})
    dof = "v" if angle == 0 else "w"
    u = static(r, [(n_el + 1, dof, P)]).displacement
    I, A = np.pi * d**4 / 64, np.pi * d**2 / 4
    c = crack_compliance(depth, d, E, NU)
    ref = P * L**3 / (3 * E * I) + P * L / (float(shear_coefficient(NU, d)) * G * A) + c * P * (L - xc) * (L - xc)
    k = 0 if dof == "v" else 1
    assert u[-1, k] == pytest.approx(ref, rel=1e-10)
    assert abs(u[-1, 1 - k]) < 1e-12 * abs(ref)  # the other plane stays put


def test_simply_supported_midspan():
    r = Rotor.from_dict(
        {
            "materials": {"steel": {"E": E, "rho": RHO, "nu": NU}},
            "shaft": [{"length": 1.27, "outer_diameter": [0.1016, 0.1016], "material": "steel", "n_elements": 6}],
            "support": [{"node": 1, "dofs": ["v", "w"]}, {"node": 7, "dofs": ["v", "w"]}],
        }
    )
    u = static(r, [(4, "v", 1000.0)]).displacement
    d, L = 0.1016, 1.27
    I, A = np.pi * d**4 / 64, np.pi * d**2 / 4
    ref = 1000 * L**3 / (48 * E * I) + 1000 * L / (4 * float(shear_coefficient(NU, d)) * G * A)
    assert u[3, 0] == pytest.approx(ref, rel=1e-10)


def test_unheld_rotor_names_the_free_motion():
    r = Rotor.from_dict(
        {
            "materials": {"steel": {"E": E, "rho": RHO, "nu": NU}},
            "shaft": [{"length": 1.0, "outer_diameter": [0.05, 0.05], "material": "steel", "n_elements": 4}],
            "support": [{"node": 3, "dofs": ["v", "w"]}],
        }
    )
    with pytest.raises(FreeMotionError, match="x-v \\(Y\\) plane.*x-w \\(Z\\) plane"):
        static(r, [(5, "v", 1.0)])
    with pytest.raises(FreeMotionError, match="torsion"):
        static(
            cantilever(3, None)
            .with_cracks(())
            .__class__.from_dict(
                {
                    "materials": {"s": {"E": E, "rho": RHO, "nu": NU}},
                    "shaft": [{"length": 1.0, "outer_diameter": [0.05, 0.05], "material": "s", "n_elements": 2}],
                    "support": [{"node": 1, "dofs": ["v", "w", "beta", "gamma"]}],
                }
            ),
            [(3, "phi", 1.0)],
        )


def stepped(crack_x: float, d1=0.05, d2=0.04, a=0.45, L=0.9, depth=0.4) -> Rotor:
    return Rotor.from_dict(
        {
            "materials": {"steel": {"E": E, "rho": RHO, "nu": NU}},
            "shaft": [
                {"length": a, "outer_diameter": [d1, d1], "material": "steel", "n_elements": 3},
                {"length": L - a, "outer_diameter": [d2, d2], "material": "steel", "n_elements": 3},
            ],
            "support": [{"node": 1, "dofs": ["v", "w", "beta", "gamma", "phi"]}],
            "crack": [{"x": crack_x, "depth": depth}],
        }
    )


@pytest.mark.parametrize("d1,d2", [(0.05, 0.04), (0.04, 0.05)])
@pytest.mark.parametrize("offset", [0.0, 1e-13, -1e-13])
def test_crack_on_a_shoulder_is_in_the_smaller_section(d1, d2, offset):
    """A crack on the node where the diameter steps sits in the thinner section (its compliance
    uses that diameter), whichever side of the node it is given on within round-off: the tip
    deflection of the stepped cantilever equals the closed form with c(D_min)."""
    a, L, P, depth = 0.45, 0.9, 250.0, 0.4
    u = static(stepped(a + offset, d1, d2), [(7, "v", P)]).displacement
    ref = 0.0
    for d, x0, x1 in ((d1, 0.0, a), (d2, a, L)):
        I, A = np.pi * d**4 / 64, np.pi * d**2 / 4
        ref += P * ((L - x0) ** 3 - (L - x1) ** 3) / (3 * E * I) + P * (x1 - x0) / (
            float(shear_coefficient(NU, d)) * G * A
        )
    ref += crack_compliance(depth, min(d1, d2), E, NU) * P * (L - a) ** 2
    assert u[-1, 0] == pytest.approx(ref, rel=1e-9)


def test_crack_through_the_wall_of_a_tube_warns():
    from symrotor.model import discretize

    def tube(depth):
        return Rotor.from_dict(
            {
                "materials": {"steel": {"E": E, "rho": RHO, "nu": NU}},
                "shaft": [
                    {
                        "length": 0.9,
                        "outer_diameter": [0.04, 0.04],
                        "inner_diameter": [0.03, 0.03],
                        "material": "steel",
                        "n_elements": 4,
                    }
                ],
                "support": [{"node": 1, "dofs": ["v", "w", "beta", "gamma", "phi"]}],
                "crack": [{"x": 0.3, "depth": depth}],
            }
        )

    with pytest.warns(UserWarning, match=r"crack\[0\]\.depth: a/D = 0.2 reaches the bore"):
        discretize(tube(0.2))  # a = 8 mm through a 5 mm wall
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        discretize(tube(0.1))  # 4 mm: inside the wall
