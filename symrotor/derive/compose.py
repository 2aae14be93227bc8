"""Compose the 10x10 element matrices from the plane blocks, for any matrix backend.

Node DOF order [v, w, beta, gamma, phi]; element vector [v1, w1, b1, g1, f1, v2, ..., f2].
Plane vectors: p_Y = [v1, gamma1, v2, gamma2] and p_Z = [w1, -beta1, w2, -beta2] (Nelson:
gamma = v', beta = -w'). The crack acts along n = (cos theta, sin theta) in (Y, Z):
    p_n = cos(theta) p_Y + sin(theta) p_Z   (cracked shape functions)
    p_t = -sin(theta) p_Y + cos(theta) p_Z  (uncracked shape functions)
The same code runs on SymPy matrices (verification), CasADi SX (generation) and batched
numpy arrays (the lambdify reference tier): `ops` supplies the backend's few primitives.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from symrotor.spec import ELEMENT, TURNING

NDOF = ELEMENT.ndof
OUTPUTS = ELEMENT.output_names
COMPOSED = OUTPUTS + TURNING.output_names  # every matrix `compose` makes (two kernels)


def _selector(rows: list[tuple[int, float]]) -> np.ndarray:
    t = np.zeros((len(rows), NDOF))
    for i, (col, sign) in enumerate(rows):
        t[i, col] = sign
    return t


T_Y = _selector([(0, 1.0), (3, 1.0), (5, 1.0), (8, 1.0)])
T_Z = _selector([(1, 1.0), (2, -1.0), (6, 1.0), (7, -1.0)])
T_PHI = _selector([(4, 1.0), (9, 1.0)])


@dataclass(frozen=True)
class Ops:
    """Backend primitives: constant matrix, transpose, scalar-times-matrix."""

    const: Callable[[np.ndarray], Any]
    tr: Callable[[Any], Any]
    scale: Callable[[Any, Any], Any]


def compose(b: Mapping[str, Any], cth: Any, sth: Any, eps: Any, ops: Ops, turning: bool = True) -> dict[str, Any]:
    """10x10 constituent matrices from the plane blocks `b` (see derive.element.BLOCKS); with
    `turning`, also those of a crack turning with the shaft (the kernel `spec.TURNING`)."""
    ty, tz, tphi = ops.const(T_Y), ops.const(T_Z), ops.const(T_PHI)
    tn = ops.scale(cth, ty) + ops.scale(sth, tz)
    tt = ops.scale(-sth, ty) + ops.scale(cth, tz)
    tr = ops.tr

    def both(key: str) -> Any:
        return tr(tn) @ b[key + "_c"] @ tn + tr(tt) @ b[key + "_u"] @ tt

    out = {k: both(k) for k in ("Mt", "Mr", "Ke", "Ks")}
    out["Mphi"] = tr(tphi) @ b["Mphi"] @ tphi
    out["Kphi"] = tr(tphi) @ b["Kphi"] @ tphi
    # Gyroscopic: G^ = int N_beta^T Ip N_gamma, Ip = 2 rho I; gamma = psi_Y, beta = -psi_Z,
    # psi_Y = cos psi_n - sin psi_t, psi_Z = sin psi_n + cos psi_t.
    n_beta_n, n_beta_t = ops.scale(-sth, tn), ops.scale(-cth, tt)  # beta = n_beta_n.psi_n + ...
    n_gam_n, n_gam_t = ops.scale(cth, tn), ops.scale(-sth, tt)
    mr_cu = b["Mr_cu"]
    ghat = ops.scale(
        2,
        tr(n_beta_n) @ b["Mr_c"] @ n_gam_n
        + tr(n_beta_n) @ mr_cu @ n_gam_t
        + tr(n_beta_t) @ tr(mr_cu) @ n_gam_n
        + tr(n_beta_t) @ b["Mr_u"] @ n_gam_t,
    )
    out["G"] = ghat - tr(ghat)
    # The gyroscopic kinetic energy is W e_dot^T G^ e (W Ip beta_dot gamma per unit length), so a
    # varying spin adds dW/dt G^ e to the equations (Lagrange: d/dt dT/de_dot - dT/de).
    out["Gst"] = ghat
    # Flexural-torsional inertia coupling from the eccentricity eps (docs/derivation.md):
    # T contains rho A eps phi_dot (-v_dot sin Wt + w_dot cos Wt); M(t) = M + 2 (Me_cos cos + Me_sin sin).
    xv = ops.scale(eps, (ops.scale(cth, tr(tn)) @ b["E_c"] - ops.scale(sth, tr(tt)) @ b["E_u"]) @ tphi)
    xw = ops.scale(eps, (ops.scale(sth, tr(tn)) @ b["E_c"] + ops.scale(cth, tr(tt)) @ b["E_u"]) @ tphi)
    out["Me_sin"] = ops.scale(-0.5, xv + tr(xv))
    out["Me_cos"] = ops.scale(0.5, xw + tr(xw))
    if turning:
        out.update(_turning(b, cth, sth, tn, tt, ops))
    return out


def _turning(b: Mapping[str, Any], cth: Any, sth: Any, tn: Any, tt: Any, ops: Ops) -> dict[str, Any]:
    """A crack that turns with the shaft (theta' = W) moves the interpolation: the field
    R(theta) [N_c tn e; N_u tt e] has the velocity R [N_c tn e' + W dN tt e; N_u tt e' + W dN tn e]
    (dN = N_c - N_u, since tn' = tt and tt' = -tn), so the kinetic energy gains
    W e'^T Wv e + (W^2 / 2) e^T Wq e (docs/derivation.md), each the sum of a translational (t,
    X = Mt) and a rotary (r, X = Mr) part:
        Wv = tn^T (X_c - X_cu) tt + tt^T (X_cu^T - X_u) tn
        Wq = tn^T D tn + tt^T D tt, D = X_c - X_cu - X_cu^T + X_u, and in Wqr also H + H^T,
    H = int Ip beta_theta^T gamma from the polar term W int Ip beta' gamma."""
    tr = ops.tr
    out = {}
    for key, tag in (("Mt", "t"), ("Mr", "r")):
        c, u, cu = b[key + "_c"], b[key + "_u"], b[key + "_cu"]
        d = c - cu - tr(cu) + u
        out["Wv" + tag] = tr(tn) @ (c - cu) @ tt + tr(tt) @ (tr(cu) - u) @ tn
        out["Wq" + tag] = tr(tn) @ d @ tn + tr(tt) @ d @ tt
    # beta = -(sin psi_n + cos psi_t), gamma = cos psi_n - sin psi_t; beta_theta = -(sin dpsi tt + cos dpsi tn)
    rc, ru, rcu = b["Mr_c"], b["Mr_u"], b["Mr_cu"]
    h = ops.scale(
        -2,
        ops.scale(sth * cth, tr(tt) @ (rc - tr(rcu)) @ tn)
        - ops.scale(sth * sth, tr(tt) @ (rcu - ru) @ tt)
        + ops.scale(cth * cth, tr(tn) @ (rc - tr(rcu)) @ tn)
        - ops.scale(cth * sth, tr(tn) @ (rcu - ru) @ tt),
    )
    out["Wqr"] = out["Wqr"] + h + tr(h)
    return out


def sympy_ops() -> Ops:
    import sympy as sp

    return Ops(const=lambda a: sp.Matrix(a.astype(int)), tr=lambda m: m.T, scale=lambda k, m: k * m)


def numpy_batch_ops() -> Ops:
    """Arrays of shape (n, r, c); scalars of shape (n,)."""

    def scale(k: Any, m: np.ndarray) -> np.ndarray:
        k = np.asarray(k, dtype=float)
        return (k.reshape(k.shape + (1, 1)) if k.ndim else k) * m

    return Ops(const=lambda a: a, tr=lambda m: np.swapaxes(m, -1, -2), scale=scale)
