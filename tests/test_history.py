"""Factored response histories: norms and differences from the factors agree with the formed
arrays, and a reduced response read through them is the one it forms."""

import numpy as np

from symrotor.model import load_rotor
from symrotor.results import Result
from symrotor.transient import Load, response
from symrotor.transient.history import LowRank
from tests.conftest import EXAMPLES

EX53 = EXAMPLES / "ex53_nelson_mcvaugh_uncracked.toml"


def _random(nt: int, n: int, r: int, seed: int) -> LowRank:
    g = np.random.default_rng(seed)
    return LowRank(g.standard_normal((nt, r)), g.standard_normal((n, r)))


def test_norm_and_bounds_match_the_formed_history():
    for nt, n, r in ((400, 300, 12), (30, 300, 40), (400, 8, 12)):
        x = _random(nt, n, r, 1)
        e = x.dense()
        assert abs(x.norm() - np.linalg.norm(e)) <= 1e-12 * np.linalg.norm(e)
        assert x.max_abs() == np.abs(e).max() <= x.max_abs_bound()
        np.testing.assert_array_equal(x.max_abs_columns(), np.abs(e).max(axis=0))
        np.testing.assert_allclose(x.column(5), e[:, 5], rtol=1e-13, atol=1e-13)


def test_difference_of_histories_sharing_columns_is_as_exact_as_formed():
    """A wide basis = the narrow one plus small columns: the change (1e-9 of the signal)
    comes out of the factors to the accuracy of the formed difference, not of the squared norms."""
    shared, extra = _random(500, 200, 20, 2), _random(500, 200, 4, 3)
    small = LowRank(1e-9 * extra.P, extra.Q)
    wide = shared.plus(small)
    d = wide.plus(shared, -1.0).norm()
    exact = np.linalg.norm(small.dense())
    assert abs(d - exact) <= 1e-5 * exact
    x0 = np.random.default_rng(4).standard_normal(200)
    assert abs(shared.about(x0).norm() - np.linalg.norm(shared.dense() - x0)) <= 1e-12 * np.linalg.norm(shared.dense())


def test_reduced_response_read_by_series_and_saved_is_the_formed_one(tmp_path):
    rotor = load_rotor(EX53)
    res = response(rotor, [Load("step", 13, "v", 1.0)], 0.01, 1e-5, "reduced", tol=0.01)
    assert isinstance(res.history, LowRank)
    np.testing.assert_allclose(res.series(13, "v"), res.displacement[:, 12, 0], rtol=0, atol=1e-15)
    assert res.as_dict()["peak"]["n13_v"] == np.abs(res.displacement[:, 12, 0]).max()
    res.save(tmp_path / "r.json")
    back = Result.load(tmp_path / "r.json")
    np.testing.assert_array_equal(back.displacement, res.displacement)
