"""Property tests (hypothesis): random elements and rotors keep the physics."""

from __future__ import annotations

import os

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symrotor.analysis.modal import modal
from symrotor.kernels import element, element_batch, element_params
from symrotor.laws.compliance import crack_compliance
from symrotor.model import Rotor

E, NU, RHO = 2.068e11, 0.3, 7833.0
G = E / (2 * (1 + NU))

element_cases = st.fixed_dictionaries(
    {
        "length": st.floats(0.01, 0.5),
        "d1": st.floats(0.02, 0.2),
        "taper": st.floats(0.4, 1.6),
        "hollow": st.floats(0.0, 0.8),
        "xi": st.floats(0.0, 1.0),
        "depth": st.floats(0.02, 0.5),
        "angle": st.floats(0.0, 360.0),
        "eps": st.floats(0.0, 1e-3),
    }
)


def _params(c):
    do = (c["d1"], c["d1"] * c["taper"])
    di = (do[0] * c["hollow"], do[1] * c["hollow"])
    comp = crack_compliance(c["depth"], do[0] + c["xi"] * (do[1] - do[0]), E, NU)
    return element_params(E, G, RHO, c["length"], do, di, c["xi"] * c["length"], comp, c["angle"], c["eps"])


# 100 cases by default; the benchmark's long profile sets SYMROTOR_FUZZ_EXAMPLES
PROPERTY_EXAMPLES = int(os.environ.get("SYMROTOR_FUZZ_EXAMPLES", "100"))


@settings(max_examples=PROPERTY_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(element_cases, min_size=1, max_size=4))
def test_random_elements_keep_symmetry_definiteness_rigid_modes(cases):
    m = element_batch(np.vstack([_params(c) for c in cases]))
    for i in range(len(cases)):
        K = m["Ke"][i] + m["Ks"][i] + m["Kphi"][i]
        M = m["Mt"][i] + m["Mr"][i] + m["Mphi"][i]
        kmax = np.abs(K).max()
        assert np.abs(K - K.T).max() <= 1e-12 * kmax
        assert np.abs(M - M.T).max() <= 1e-12 * np.abs(M).max()
        assert np.abs(m["G"][i] + m["G"][i].T).max() == 0.0
        ev = np.linalg.eigvalsh(K)
        assert ev.min() > -1e-9 * ev.max()
        assert int(np.sum(ev < 1e-9 * ev.max())) == 5
        assert np.linalg.eigvalsh(M).min() > 0


@settings(max_examples=100, deadline=None)
@given(element_cases)
def test_zero_compliance_is_continuous(c):
    do = (c["d1"], c["d1"] * c["taper"])
    base = element(E, G, RHO, c["length"], do)
    tiny = element(
        E, G, RHO, c["length"], do, crack_x=c["xi"] * c["length"], crack_compliance=1e-18, crack_angle=c["angle"]
    )
    assert np.abs(tiny.K - base.K).max() <= 1e-9 * np.abs(base.K).max()
    assert np.abs(tiny.M - base.M).max() <= 1e-9 * np.abs(base.M).max()


def _rotor(x: float, depth: float | None) -> Rotor:
    d = {
        "materials": {"s": {"E": E, "rho": RHO, "nu": NU}},
        "shaft": [{"length": 1.0, "outer_diameter": [0.06, 0.04], "material": "s", "n_elements": 8}],
        "support": [{"node": 1, "dofs": ["v", "w", "phi"]}, {"node": 9, "dofs": ["v", "w"]}],
    }
    if depth is not None:
        d["crack"] = [{"x": x, "depth": depth}]
    return Rotor.from_dict(d)


@settings(max_examples=12, deadline=None)
@given(st.floats(0.05, 0.95), st.floats(0.05, 0.4), st.floats(0.01, 0.1))
def test_deeper_crack_never_raises_the_first_frequency(x, depth, extra):
    f0 = modal(_rotor(x, None), 0.0, 2).modes[0].frequency
    f1 = modal(_rotor(x, depth), 0.0, 2).modes[0].frequency
    f2 = modal(_rotor(x, depth + extra), 0.0, 2).modes[0].frequency
    assert f2 <= f1 * (1 + 1e-9) <= f0 * (1 + 2e-9)
