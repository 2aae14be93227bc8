"""The crack's whole bending flexibility (symrotor/laws/compliance.py, `bending_compliances`): the
literature's full-domain values, ROSS 3.1.0's table on its own conventions, and an own
quadrature of the strip integrals at ten depths."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import integrate

from symrotor.laws.compliance import bending_compliances, strip_factor_squared, strip_factor_tension
from tests.conftest import DATA

ROSS = json.loads((DATA / "ross_papadopoulos.json").read_text())  # ROSS 3.1.0 PAPADOPOULOS.csv rows


@pytest.mark.parametrize("depth,c55,c44", [(0.25, 1.2215, 0.2465), (0.40, 3.9735, 1.6551), (0.50, 7.7904, 5.2664)])
def test_full_domain_values_of_the_literature(depth, c55, c44):
    """Papadopoulos & Dimarogonas's full-domain c55 and c44 (c_bar = c E R^3 / (1 - nu^2)) to
    the 4 decimals tabulated; the whole crack has no c45 (its integrand is odd in x)."""
    b = bending_compliances(depth)
    assert b.c55 == pytest.approx(c55, abs=5e-5) and b.c44 == pytest.approx(c44, abs=5e-5)
    assert b.c45 == 0.0


def _own(depth: float, weight, factor) -> float:
    """32/pi int_0^b int_0^top a weight(x) factor(a/h) da dx by plain nested quadrature in the
    crack's own coordinates (a / R, x / R; no change to s = a / h)."""
    alpha = 2 * depth
    b = np.sqrt(1 - (1 - alpha) ** 2)

    def over_x(x: float) -> float:
        h, top = 2 * np.sqrt(1 - x * x), np.sqrt(1 - x * x) - (1 - alpha)
        return weight(x) * integrate.quad(lambda a: a * factor(a / h), 0, top, epsrel=1e-11, limit=200)[0]

    return 32 / np.pi * integrate.quad(over_x, 0, b, epsrel=1e-10, limit=200)[0]


@pytest.mark.parametrize("row", ROSS["rows"], ids=lambda r: f"a/R={r['a_over_R']:.1f}")
def test_half_domain_block_against_ross_table_and_own_quadrature(row):
    """At a/R = 0.1 ... 1.0 (a/D 0.05 ... 0.5): the half-domain c44 and c45 by an independent
    quadrature to 1e-8, and against ROSS's table (5 significant digits): its c44 is the half
    domain's, its c55 the full domain's, its c45 twice the Castigliano value. The block is
    positive definite; ROSS's, assembled as ROSS does, is not."""
    depth = row["a_over_R"] / 2
    half, full = bending_compliances(depth, "half"), bending_compliances(depth)
    own44 = _own(depth, lambda x: x * x, lambda s: strip_factor_tension(s) ** 2)
    own45 = _own(
        depth, lambda x: x * np.sqrt(1 - x * x), lambda s: strip_factor_tension(s) * np.sqrt(strip_factor_squared(s))
    )
    own55 = _own(depth, lambda x: 1 - x * x, strip_factor_squared)
    assert half.c44 == pytest.approx(own44, rel=1e-8)
    assert half.c45 == pytest.approx(own45, rel=1e-8)
    assert half.c55 == pytest.approx(own55, rel=1e-8) and full.c55 == pytest.approx(2 * own55, rel=1e-8)
    assert half.c44 == pytest.approx(row["c44"], rel=2e-5)
    assert full.c55 == pytest.approx(row["c55"], rel=2e-5)
    assert 2 * half.c45 == pytest.approx(row["c45"], rel=2e-5)
    assert np.linalg.eigvalsh(half.matrix()).min() > 0
    ross = np.array([[row["c55"], row["c45"]], [row["c45"], row["c44"]]])
    assert np.linalg.eigvalsh(ross).min() < 0


def test_depth_outside_the_range_is_refused():
    for bad in (0.0, 0.51):
        with pytest.raises(ValueError, match="crack depth"):
            bending_compliances(bad)
    with pytest.raises(ValueError, match="domain"):
        bending_compliances(0.2, "quarter")
