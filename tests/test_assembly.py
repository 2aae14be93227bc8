"""Global assembly through the kernel's sparse layout (`symrotor.shaft_csr`), against a naive dense
assembly that adds each element's dense 10 x 10 outputs at its DOFs in a Python loop."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.assembly import ROTARY, assemble_system, shaft_matrices
from symrotor.kernels import element_batch
from symrotor.model import Rotor, discretize
from symrotor.spec import ELEMENT, NDN


def naive(disc) -> dict[str, np.ndarray]:
    """Dense global matrices by group: element e's outputs added at DOFs 5e .. 5e + 9."""
    mats = element_batch(disc.params)
    ndof = NDN * (disc.n_elements + 1)
    out = {}
    for g, names in ELEMENT.groups.items():
        X = np.zeros((ndof, ndof))
        for e in range(disc.n_elements):
            for k in names:
                if disc.no_rotary is not None and disc.no_rotary[e] and k in ROTARY:
                    continue
                X[NDN * e : NDN * e + 10, NDN * e : NDN * e + 10] += mats[k][e]
        out[g] = X
    return out


def mixed_rotor() -> Rotor:
    """Euler-Bernoulli, Timoshenko and eccentric tube segments, tapers and a crack."""
    return Rotor.from_dict(
        {
            "materials": {"s": {"E": 2e11, "rho": 7800.0, "nu": 0.3}},
            "shaft": [
                {
                    "length": 0.4,
                    "outer_diameter": [0.1, 0.06],
                    "material": "s",
                    "n_elements": 5,
                    "beam": "euler-bernoulli",
                },
                {"length": 0.3, "outer_diameter": [0.06, 0.06], "material": "s", "n_elements": 3},
                {
                    "length": 0.5,
                    "outer_diameter": [0.05, 0.05],
                    "inner_diameter": [0.02, 0.02],
                    "material": "s",
                    "n_elements": 4,
                    "eccentricity": 1e-3,
                },
            ],
            "crack": [{"x": 0.55, "depth": 0.3}],
            "support": [{"node": 1, "dofs": ["v", "w", "phi"]}],
        }
    )


@pytest.mark.parametrize("chunk", [1, 3, 5, 100])
def test_chain_assembly_matches_naive_dense_assembly(chunk):
    disc = discretize(mixed_rotor())
    ref = naive(disc)
    got = shaft_matrices(disc, chunk)
    assert set(got) == set(ref)
    for g, X in ref.items():
        A = got[g]
        assert A.has_canonical_format  # sorted, no duplicates: what scipy's solvers expect
        np.testing.assert_allclose(A.toarray(), X, rtol=0, atol=1e-13 * max(np.abs(X).max(), 1e-300), err_msg=g)


def test_one_element_and_uniform_zero_groups():
    """A single element (first node = last but one) and groups that are zero everywhere (no
    eccentricity: Me_cos, Me_sin stay empty; no crack: Wv, Wq)."""
    r = Rotor.from_dict(
        {
            "materials": {"s": {"E": 2e11, "rho": 7800.0, "nu": 0.3}},
            "shaft": [{"length": 0.4, "outer_diameter": [0.1, 0.1], "material": "s", "n_elements": 1}],
            "support": [{"node": 1, "dofs": ["v", "w", "beta", "gamma", "phi"]}],
        }
    )
    disc = discretize(r)
    got = shaft_matrices(disc, 1)
    for g, X in naive(disc).items():
        np.testing.assert_allclose(got[g].toarray(), X, rtol=0, atol=1e-13 * max(np.abs(X).max(), 1e-300))
    assert got["Me_cos"].nnz == 0 and got["Me_sin"].nnz == 0
    assert assemble_system(r).Wv.nnz == 0 and assemble_system(r).Wq.nnz == 0  # no crack
    assert assemble_system(r).K.shape == (10, 10)
