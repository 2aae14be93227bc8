"""Element checks of `symrotor verify` run as tests, plus the crack compliance."""

from __future__ import annotations

import pytest

from symrotor import verify


@pytest.mark.parametrize("group", [verify._matrix_properties, verify._cantilever, verify._frustum,
                                   verify._compliance, verify._tiers])  # fmt: skip
def test_verify_group(group):
    for c in group():
        assert c.passed, f"{c.name}: {c.value} vs {c.reference}"


def test_compliance_monotone_and_validated():
    from symrotor.compliance import crack_compliance, dimensionless_compliance

    vals = [dimensionless_compliance(d) for d in (0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6)]
    assert all(b > a for a, b in zip(vals, vals[1:], strict=False))
    with pytest.raises(ValueError):
        dimensionless_compliance(1.0)
    # scaling: c ~ (1 - nu^2) / (E R^3)
    assert crack_compliance(0.3, 0.1, 2e11, 0.3) == pytest.approx(8 * crack_compliance(0.3, 0.2, 2e11, 0.3))
