"""Complex blocks read as real: the in-place products and norms equal numpy's complex ones."""

import numpy as np
import scipy.sparse as sps

from symrotor.analysis.complex_blocks import column_norms, sparse_times


def test_real_view_products_and_norms_equal_the_complex_ones():
    g = np.random.default_rng(0)
    S = sps.random(300, 300, density=0.05, format="csr", random_state=1)
    X = g.standard_normal((300, 12)) + 1j * g.standard_normal((300, 12))
    for x in (X, X[:, 3:9], np.asfortranarray(X), X.real.copy()):  # contiguous, a column block, F order, real
        np.testing.assert_allclose(sparse_times(S, x), S @ x, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(sparse_times(S.toarray(), x), S.toarray() @ x, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(column_norms(x), np.linalg.norm(x, axis=0), rtol=1e-14)
    Sc = S * (1 + 2j)  # a complex matrix takes numpy's own product
    np.testing.assert_allclose(sparse_times(Sc, X), Sc @ X, rtol=1e-13)
