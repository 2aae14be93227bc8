"""Element checks of `symrotor verify` run as tests, plus the crack compliance."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor import verify
from symrotor.spec import ELEMENT, TURNING


@pytest.mark.parametrize(
    "group",
    [
        verify.check_matrix_properties,
        verify.check_cantilever,
        verify.check_frustum,
        verify.check_compliance,
        # the tiers against SymPy for both kernels, 1000 elements: tests/test_kernels.py's
        # test_tiers_agree_on_random_elements is its twin on 300
        pytest.param(verify.check_tiers, marks=pytest.mark.slow),
    ],
)
def test_verify_group(group):
    for c in group():
        assert c.passed, f"{c.name}: {c.value} vs {c.reference}"


def test_compliance_monotone_and_validated():
    from symrotor.laws.compliance import crack_compliance, dimensionless_compliance

    depths = np.linspace(0.01, 0.5, 50)
    vals = [dimensionless_compliance(d) for d in depths]
    assert all(b > a for a, b in zip(vals, vals[1:], strict=False))
    # shallow cracks, closed form: F -> F(0) = 1.122, top(x) -> a - x^2/2 over |x| <= sqrt(2a), so
    # c_bar -> (16/pi) F(0)^2 (16/15) sqrt(2) a^(5/2), a = 2 depth
    for d in (1e-5, 1e-4):
        a = 2 * d
        shallow = 16 / np.pi * 1.122**2 * 16 / 15 * np.sqrt(2) * a**2.5
        assert dimensionless_compliance(d) == pytest.approx(shallow, rel=20 * a)
    for bad in (0.0, 0.5000001, 0.7, 1.0):
        with pytest.raises(ValueError):
            dimensionless_compliance(bad)
    # scaling: c ~ (1 - nu^2) / (E R^3)
    assert crack_compliance(0.3, 0.1, 2e11, 0.3) == pytest.approx(8 * crack_compliance(0.3, 0.2, 2e11, 0.3))


def test_every_output_equals_the_quadrature_of_the_energies():
    """An independent numerical path (symrotor.quadrature: the fields at Gauss points, the
    energies integrated directly, M_e from the offset mass centre's kinetic energy) gives every
    kernel output, both triangles, on random cracked tapered hollow eccentric elements."""
    from symrotor.verify import quadrature_checks

    checks = quadrature_checks(n=24, seed=9)
    assert len(checks) == len(ELEMENT.outputs) + len(TURNING.outputs) and all(c.passed for c in checks), [
        (c.name, c.value) for c in checks if not c.passed
    ]
