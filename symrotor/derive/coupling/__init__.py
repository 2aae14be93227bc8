"""Derivation of the two-node coupling element: springs and dampers between the same DOFs of
two nodes (a flexible coupling, or any connection in parallel with the shaft).

    V = 1/2 sum_d k_d (q2_d - q1_d)^2,   D = 1/2 sum_d c_d (q2_d' - q1_d')^2

over the node DOFs d (k_lat for v and w, k_ang for beta and gamma, k_tor for phi; c the
same), and K = d^2 V / dq^2, C = d^2 D / dq'^2 are their Hessians. A derivation of its own,
with its own source hash (this folder): the Timoshenko element's derivation, and its kernels,
are unchanged by it.
"""

from __future__ import annotations

from pathlib import Path

from symrotor.derive.source_hash import hash_files

_HERE = Path(__file__).resolve().parent

# the element's inputs (the kernel spec's, in order) and which of them acts on each node DOF
STIFFNESS_OF = {"v": "k_lat", "w": "k_lat", "beta": "k_ang", "gamma": "k_ang", "phi": "k_tor"}
DAMPING_OF = {"v": "c_lat", "w": "c_lat", "beta": "c_ang", "gamma": "c_ang", "phi": "c_tor"}


def derivation_hash() -> str:
    """Hex digest of this derivation's source (every file of this folder)."""
    return hash_files(sorted(_HERE.glob("*.py")), _HERE)


def derive(node_dofs: tuple[str, ...], inputs: tuple[str, ...]) -> tuple[dict, list]:
    """({"Kc": K, "Cc": C} as SymPy matrices over the element DOFs, node 1's then node 2's,
    [the symbols named `inputs`, in order])."""
    import sympy as sp

    sym = {name: sp.Symbol(name, real=True) for name in inputs}
    n = len(node_dofs)
    q = sp.symbols(f"q0:{2 * n}", real=True)
    qd = sp.symbols(f"qd0:{2 * n}", real=True)
    V = sum(sym[STIFFNESS_OF[d]] * (q[n + i] - q[i]) ** 2 for i, d in enumerate(node_dofs)) / 2
    D = sum(sym[DAMPING_OF[d]] * (qd[n + i] - qd[i]) ** 2 for i, d in enumerate(node_dofs)) / 2
    return {"Kc": sp.hessian(V, q), "Cc": sp.hessian(D, qd)}, [sym[name] for name in inputs]
