"""The eccentric shaft's complete terms (eccentricity_terms = "complete"): the distributed
unbalance rho A eps W^2 and the terms in W eps phi, checked against closed forms and an
independent integration of the equations written out from the kinetic energy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from symrotor.analysis.harmonic import unbalance_response
from symrotor.analysis.modal import modal
from symrotor.assembly import assemble_system, dof_index, eccentricity_coupling, rotating_load
from symrotor.kernels import shear_coefficient
from symrotor.model import InputError, Rotor
from symrotor.transient import response
from symrotor.verify import ss_shaft

E, RHO, NU, D, L, EPS = 2.068e11, 7833.0, 0.3, 0.1016, 1.27, 1e-3


def eccentric(n: int = 8, speed: float = 0.0, terms: str = "complete") -> Rotor:
    d = ss_shaft(n, speed).to_dict()
    d["shaft"][0]["eccentricity"] = EPS
    d["eccentricity_terms"] = terms
    return Rotor.from_dict(d)


def test_distributed_unbalance_is_the_consistent_load_of_rho_a_eps():
    """f_c = int rho A eps N_v^T dx: rho A eps l at interior v DOFs, half at the ends, and the
    end moments +-rho A eps l^2 / 12 at gamma (the uniform load's consistent vector)."""
    n = 8
    rotor = eccentric(n)
    system = assemble_system(rotor)
    f_c, f_s = rotating_load(system, rotor)
    q, le = RHO * np.pi * D**2 / 4 * EPS, L / n
    v = [dof_index(k, "v") for k in range(1, n + 2)]
    np.testing.assert_allclose(f_c[v], q * le * np.r_[0.5, np.ones(n - 1), 0.5], rtol=1e-12)
    g1, g2 = dof_index(1, "gamma"), dof_index(n + 1, "gamma")
    assert f_c[g1] == pytest.approx(q * le**2 / 12, rel=1e-10) and f_c[g2] == pytest.approx(-q * le**2 / 12, rel=1e-10)
    w = [dof_index(k, "w") for k in range(1, n + 2)]
    np.testing.assert_allclose(f_s[w], f_c[v], rtol=1e-12)  # the same load, a quarter turn later
    Xv, Xw = eccentricity_coupling(system)
    np.testing.assert_allclose((Xv + Xv.T).toarray(), -2 * system.Me_sin.toarray(), atol=1e-18)
    paper = eccentric(n, terms="paper")
    assert not np.any(rotating_load(assemble_system(paper), paper)[0])  # the paper's model has no such load


def test_slow_whirl_deflects_as_the_uniform_centrifugal_load():
    """Far below the first critical speed the unbalance response of the eccentric shaft is
    the static deflection under q = rho A eps W^2: 5 q L^4 / 384 EI + q L^2 / 8 kappa G A."""
    rotor = eccentric(8)
    w1 = modal(rotor, 0.0, 2).modes[0].frequency
    W = 1e-3 * w1
    res = unbalance_response(rotor, np.array([W]), nodes=[5])
    G = E / (2 * (1 + NU))
    A, I = np.pi * D**2 / 4, np.pi * D**4 / 64
    q = RHO * A * EPS * W**2
    ref = 5 * q * L**4 / (384 * E * I) + q * L**2 / (8 * float(shear_coefficient(NU, D)) * G * A)
    assert res.amplitude(5, "v")[0] == pytest.approx(ref, rel=1e-5)
    assert res.amplitude(5, "w")[0] == pytest.approx(ref, rel=1e-5)  # a circular forward orbit
    with pytest.raises(InputError, match="nothing drives"):
        unbalance_response(eccentric(8, terms="paper"), np.array([W]))


def test_complete_terms_solve_the_equations_of_the_kinetic_energy():
    """Against DOP853 on M(t) e'' + (M'(t) + C + W G + C_e(t)) e' + (K + K_e(t)) e = F(t), written
    out here from T = 1/2 rho A |(v + eps cos(th + phi), w + eps sin(th + phi))'|^2 linearized:
    C_e = W cos th (Xv^T - Xv) + W sin th (Xw^T - Xw), K_e = W^2 (sin th Xv - cos th Xw),
    F = W^2 (cos th Xv 1_phi + sin th Xw 1_phi)."""
    W, T = 300.0, 0.02  # a turn
    rotor = eccentric(4, W)  # DOP853's step is bound by the highest mode: 4 elements, not 6 (12 s)
    res = response(rotor, [], T, 2e-5, "full", tol=1e-6, watch=("lateral", "torsion"))  # what is compared
    s = assemble_system(rotor)
    f = s.free
    M, C, G, K, Mc, Ms = (getattr(s, k)[f][:, f].toarray() for k in ("M", "C", "G", "K", "Me_cos", "Me_sin"))
    Xv, Xw = (x[f][:, f].toarray() for x in eccentricity_coupling(s))
    phi1 = (np.arange(s.ndof) % 5 == 4).astype(float)
    Fv, Fw = ((x @ phi1)[f] for x in eccentricity_coupling(s))
    n = len(f)

    def rhs(t, x):
        e, v = x[:n], x[n:]
        c, sn = np.cos(W * t), np.sin(W * t)
        Mt = M + 2 * (Mc * c + Ms * sn)
        dM = 2 * W * (-Mc * sn + Ms * c)
        Ce = W * c * (Xv.T - Xv) + W * sn * (Xw.T - Xw)
        Ke = W * W * (sn * Xv - c * Xw)
        F = W * W * (c * Fv + sn * Fw)
        return np.concatenate([v, np.linalg.solve(Mt, F - (dM + C + W * G + Ce) @ v - (K + Ke) @ e)])

    # rtol 1e-8: the reference 1e3 times inside the 1e-5 bar
    ref = solve_ivp(rhs, (0, T), np.zeros(2 * n), method="DOP853", t_eval=res.t, rtol=1e-8, atol=1e-18)
    for node, dof in ((3, "v"), (3, "w"), (5, "phi")):
        i = int(np.searchsorted(f, dof_index(node, dof)))
        err = np.linalg.norm(res.series(node, dof) - ref.y[i]) / np.linalg.norm(ref.y[i])
        assert err < 1e-5, (node, dof, err)


def test_bad_eccentricity_terms():
    d = ss_shaft(4).to_dict()
    d["eccentricity_terms"] = "full"
    with pytest.raises(InputError, match="eccentricity_terms: expected one of paper, complete"):
        Rotor.from_dict(d)
