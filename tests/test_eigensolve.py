"""The partial eigensolver and the verified reduced basis, against dense LAPACK on the same
pencils (an independent solver: QR on S = -A^-1 B)."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.analysis import eigensolve as es
from symrotor.analysis.campbell import campbell
from symrotor.analysis.modal import SHIFT, eigen_pencil, modal
from symrotor.analysis.ritz import RitzBasis, backward_error
from symrotor.analysis.state import state_matrices
from symrotor.assembly import assemble_system
from symrotor.model import Rotor


def bearing_shaft(n: int, cross: float = 0.0, speed: float = 3000.0) -> Rotor:
    """A 1.5 m shaft with one disk on damped bearings, torsion free (a rigid-body mode),
    optionally with cross-coupled bearing stiffness (non-symmetric K)."""
    brg = {"kyy": 2e7, "kzz": 3e7, "kyz": cross, "kzy": -cross, "cyy": 2e3, "czz": 1e3}
    return Rotor.from_dict(
        {
            "speed": speed,
            "materials": {"steel": {"E": 2.068e11, "rho": 7833.0, "nu": 0.3}},
            "shaft": [{"length": 1.5, "outer_diameter": [0.06, 0.06], "material": "steel", "n_elements": n}],
            "disk": [{"node": n // 3 + 1, "mass": 12.0, "Ip": 0.12, "Id": 0.06}],
            "bearing": [{"node": 1, **brg}, {"node": n + 1, **brg}],
        }
    )


def lowest(lam: np.ndarray, k: int) -> np.ndarray:
    lam = lam[np.abs(lam) > 1.0]  # the rigid-body pair of free torsion
    return lam[np.argsort(np.abs(lam))][:k]


def assert_biorthonormal(A, eig, k: int) -> None:
    """L^T A R = I on the lowest k pairs (the margin Arnoldi adds converges less far),
    off-diagonals relative to the vectors' norms."""
    R, L = eig.R[:, :k], eig.L[:, :k]
    AR = A @ R
    LA = L.T @ AR
    scale = np.outer(np.linalg.norm(L, axis=0), np.linalg.norm(AR, axis=0))
    np.testing.assert_allclose(np.diag(LA), 1.0, atol=1e-10)
    assert np.max(np.abs(LA - np.eye(k)) / scale) < 1e-9


@pytest.mark.parametrize("cross", [0.0, 5e6])
def test_partial_solver_matches_dense_with_left_vectors(cross):
    A, B = state_matrices(assemble_system(bearing_shaft(60, cross)), 3000.0)
    assert A.shape[0] > es.DENSE_STATES  # the partial path is the one taken
    lam, R, L = es.nearest(A, B, 24, left=True, sigma=SHIFT)
    ref = es.dense(A, B, left=False)[0]
    for x in lowest(lam, 20):  # ARPACK's tolerance is 1e-10; cross-coupling makes the pencil non-normal
        assert np.min(np.abs(ref - x)) / abs(x) < 1e-9
    assert es.checked(A, B, lam, R, L, left=True).all()
    assert_biorthonormal(A, eigen_pencil(A, B, n_modes=10, n_rigid=2), 20)


@pytest.mark.parametrize("k", [24, 26, 30])
def test_partial_solver_returns_only_true_eigenvalues_with_free_torsion(k, example):
    """Nelson-McVaugh (torsion free: a rigid-body double zero). Every eigenvalue the partial
    solver returns is one of the dense spectrum's; a shift too near the double zero made the
    shifted pencil singular to rounding and Arnoldi return a spurious unstable quartet that passed
    the normwise residual check (and a false instability warning in reduced responses)."""
    A, B = state_matrices(assemble_system(example("ex53_nelson_mcvaugh_uncracked.toml")), 2000.0)
    assert A.shape[0] > es.DENSE_STATES
    lam = es.ShiftInvert(A, B, SHIFT).eigs(k, left=True)[0]
    ref = es.dense(A, B, left=False)[0]
    flex = np.abs(lam) > 1.0
    dist = np.min(np.abs(ref[None, :] - lam[flex, None]), axis=1) / np.abs(lam[flex])
    assert dist.max() < 1e-7  # dense LAPACK itself is accurate to ~2e-9 here
    assert lam[flex].real.max() < 1e-6 * np.abs(lam[flex]).max()  # the rotor is stable at 2000 rad/s


def test_partial_solver_pairs_repeated_eigenvalues():
    """Isotropic, undamped, at rest: every bending eigenvalue is double, and the left and
    right Arnoldi runs each return some basis of each double eigenspace; the result must still
    be biorthonormal."""
    rotor = Rotor.from_dict(
        {
            "speed": 0.0,
            "materials": {"steel": {"E": 2.068e11, "rho": 7833.0, "nu": 0.3}},
            "shaft": [{"length": 1.27, "outer_diameter": [0.1016, 0.1016], "material": "steel", "n_elements": 40}],
            "support": [{"node": 1, "dofs": ["v", "w", "phi"]}, {"node": 41, "dofs": ["v", "w"]}],
        }
    )
    A, B = state_matrices(assemble_system(rotor), 0.0)
    assert_biorthonormal(A, eigen_pencil(A, B, n_modes=8, n_rigid=0), 16)


def test_residual_check_rejects_a_wrong_pair():
    A, B = state_matrices(assemble_system(bearing_shaft(20)), 3000.0)
    lam, R, L = es.dense(A, B)
    assert es.checked(A, B, lam, R, L, left=True).all()
    R2 = R.copy()
    R2[:, 3] += 1e-4 * np.linalg.norm(R2[:, 3])  # a slightly wrong vector
    assert not es.checked(A, B, lam, R2, L, left=True)[3]


@pytest.mark.filterwarnings("ignore:.*unstable at:UserWarning")  # 5e6 cross-coupling destabilizes a mode
@pytest.mark.parametrize("cross", [0.0, 5e6])
def test_campbell_on_the_reduced_basis_matches_exact_modes(cross):
    rotor = bearing_shaft(60, cross)
    speeds = np.linspace(0.0, 6000.0, 7)
    c = campbell(rotor, speeds, 6)
    for i, w in enumerate(speeds):
        exact = modal(rotor, w, 12).frequencies
        for f in c.frequencies[i]:
            assert np.min(np.abs(exact - f)) / f < 1e-7


def test_ritz_pairs_pass_the_backward_error_check_and_enrich():
    system = assemble_system(bearing_shaft(80, 5e6))
    basis = RitzBasis.build(system, 2)  # a basis for 2 pairs, asked for 10: it must enrich
    size = basis.Q.shape[1]
    eig = basis.eigen(5000.0, 10, n_rigid=2)
    assert eig is not None and basis.Q.shape[1] > size
    up = eig.lam.imag >= 0
    n = len(system.free)
    err = backward_error(basis.mats, basis.norms, eig.lam[up], eig.R[n:, up], 5000.0)
    assert err.max() <= 1e-6


@pytest.mark.parametrize(("cross", "speed"), [(0.0, 3000.0), (5e6, 3000.0), (0.0, 0.0)])
def test_symmetric_ritz_pairs_match_the_dense_spectrum_with_left_vectors(cross, speed):
    """The lowest pairs of a large model come from a Ritz basis (undamped modes by symmetric
    Lanczos, enriched with their responses to damping and gyroscopic forces): the same
    eigenvalues as the dense spectrum, right and left vectors passing the residual check and
    bi-orthonormal; cross-coupled bearings (non-symmetric K), gyroscopic, and at rest (every
    eigenvalue of the torsion-free... shaft double in the two planes)."""
    A, B = state_matrices(assemble_system(bearing_shaft(60, cross, speed)), speed)
    lam, R, L = es.ritz_lowest(A, B, 24, left=True)
    ref = es.dense(A, B, left=False)[0]
    for x in lowest(lam, 20):
        assert np.min(np.abs(ref - x)) / abs(x) < 1e-9
    assert es.checked(A, B, lam, R, L, left=True).all()
    # the path nearest() takes from RITZ_STATES on, with the bi-orthonormal left vectors
    old = es.RITZ_STATES
    try:
        es.RITZ_STATES = 0
        assert_biorthonormal(A, eigen_pencil(A, B, n_modes=10, n_rigid=2), 20)
    finally:
        es.RITZ_STATES = old


def test_dense_solves_the_decoupled_parts_apart():
    """Torsion and bending are independent parts of an uncracked rotor: solved one at a time,
    the eigenvalues are those of the whole state matrix, every pair passes its residual check,
    and each vector is zero outside its own part."""
    A, B = state_matrices(assemble_system(bearing_shaft(20, 5e6)), 3000.0)
    M, Cs, K = es.dense_blocks(A, B)
    parts = es.decoupled(M, Cs, K)
    n = len(M)
    assert len(parts) == 2 and sorted(map(len, parts)) == [n // 5, 4 * n // 5]  # phi; v, w, beta, gamma
    lam, R, L = es.dense(A, B)
    whole = np.linalg.eigvals(es.state_operator(A, B))
    big = np.abs(whole) > 1.0  # the rigid-body pair of free torsion is a double zero
    for x in whole[big]:
        assert np.min(np.abs(lam - x)) <= 1e-9 * abs(x)
    assert es.checked(A, B, lam, R, L, left=True).all()
    torsion = np.concatenate([parts[1], n + parts[1]])
    other = np.setdiff1d(np.arange(2 * n), torsion)
    in_torsion = np.abs(R[torsion]).sum(axis=0) > 0
    assert in_torsion.sum() == 2 * len(parts[1])
    assert not np.abs(R[np.ix_(other, np.flatnonzero(in_torsion))]).any()


def test_reduction_forms_only_the_left_vectors_a_basis_takes():
    """The reduction's spectrum projects on the left vectors without forming them, and forms
    (and checks) only the columns a basis takes: both agree with L^T A R = I and L^T v."""
    import scipy.sparse as sps

    from symrotor.transient.basis_control import Spectrum

    A, B = state_matrices(assemble_system(bearing_shaft(20, 5e6)), 3000.0)
    spec = Spectrum(sps.csr_matrix(A), sps.csr_matrix(B), 2)
    eig = spec.lowest(8)
    assert spec.complete and not spec.verified.any()
    take = np.arange(12)
    L = spec.left(take)
    assert spec.verified[take].all() and not spec.verified[12:].any()
    LA = L.T @ (A @ eig.R[:, take])
    np.testing.assert_allclose(LA, np.eye(12), atol=1e-9)
    v = np.random.default_rng(0).standard_normal(A.shape[0])
    np.testing.assert_allclose(spec.project(v)[take], L.T @ v, rtol=1e-9, atol=1e-12 * np.abs(L.T @ v).max())


def test_block_residuals_equal_the_state_pencil_ones():
    """The residual check on the blocks (M, Cs, K) gives the state pencil's residuals and norms,
    right and adjoint, and the same products with A."""
    A, B = state_matrices(assemble_system(bearing_shaft(20, 5e6)), 3000.0)
    lam, R, L = es.dense(A, B)
    blocks = es.StateBlocks(*es.state_blocks(A, B))
    full = es.ResidualCheck(A, B)
    for adjoint, X in ((False, R), (True, L)):
        got, want = blocks.residuals(lam, X, adjoint), full.residuals(lam, X, adjoint)
        np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-18)
    X = np.random.default_rng(0).standard_normal((A.shape[0], 3))
    np.testing.assert_allclose(blocks @ X, A @ X, rtol=1e-14, atol=1e-14 * np.abs(A @ X).max())


def test_large_model_lowest_modes_never_form_the_state_matrices(monkeypatch):
    """The lowest modes of a model from RITZ_STATES states come from the Ritz path on the
    blocks: the 2n x 2n matrices are never formed (3.2 kB per element at 10^5 elements)."""
    import symrotor.analysis.modal as modal_module

    def refuse(*_):
        raise AssertionError("the state pencil was formed")

    monkeypatch.setattr(es, "RITZ_STATES", 0)
    monkeypatch.setattr(modal_module, "state_pencil", refuse)
    system = assemble_system(bearing_shaft(60, 5e6))
    eig = modal_module.eigen(system, 3000.0, 10, left=True)
    monkeypatch.undo()
    A, B = state_matrices(system, 3000.0)
    ref = es.dense(A, B, left=False)[0]
    for x in eig.lam[:20]:
        assert np.min(np.abs(ref - x)) / abs(x) < 1e-9
    assert es.checked(A, B, eig.lam, eig.R, eig.L, left=True).all()
    assert_biorthonormal(A, eig, 20)
