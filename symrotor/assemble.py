"""Stage 5 — assembly: all shaft elements in one kernel call, then sparse global matrices.

Global DOF index of (node n, dof d) is 5 (n - 1) + d with d in [v, w, beta, gamma, phi].
Rigid supports are eliminated: `free` lists the retained DOFs; `expand` puts results back.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sps

from symrotor.kernels import element_batch
from symrotor.model import DOF_NAMES, Discretization, Rotor, discretize

NDN = 5  # DOFs per node


@dataclass(frozen=True)
class System:
    """Assembled matrices (CSR, all DOFs) of M e'' + (W G + C) e' + K e = Q.

    M includes shaft and disks; Me_cos/Me_sin the eccentricity coupling (M(t) = M +
    2 (Me_cos cos Wt + Me_sin sin Wt)); G per unit spin speed; C and K include bearings.
    Ke_crack: the stiffness of the cracked elements' crack-plane parts, kept separately so
    that time-varying crack models can rebuild K (see response.crack_models).
    """

    M: sps.csr_matrix
    G: sps.csr_matrix
    K: sps.csr_matrix
    C: sps.csr_matrix
    Me_cos: sps.csr_matrix
    Me_sin: sps.csr_matrix
    free: np.ndarray
    n_nodes: int
    speed: float
    disc: Discretization

    @property
    def ndof(self) -> int:
        return NDN * self.n_nodes

    def reduced(self, name: str) -> sps.csr_matrix:
        """Matrix `name` restricted to the free DOFs."""
        m = getattr(self, name)
        return m[self.free][:, self.free]

    def expand(self, x: np.ndarray) -> np.ndarray:
        """Free-DOF vector(s) (first axis) -> all DOFs, zeros at constrained ones."""
        out = np.zeros((self.ndof,) + x.shape[1:], dtype=x.dtype)
        out[self.free] = x
        return out


def dof_index(node: int, dof: str | int) -> int:
    """Global index of a DOF; node numbered from 1, dof by name or 0..4."""
    d = DOF_NAMES.index(dof) if isinstance(dof, str) else int(dof)
    return NDN * (node - 1) + d


def element_dofs(n_el: int) -> np.ndarray:
    """(n_el, 10) global DOF indices of each element."""
    return NDN * np.arange(n_el)[:, None] + np.arange(2 * NDN)[None, :]


def element_free_positions(system: System, e: int) -> tuple[np.ndarray, np.ndarray]:
    """(local indices 0..9, positions among the free DOFs) of element e's unconstrained DOFs."""
    pos = {int(g): i for i, g in enumerate(system.free)}
    pairs = [(a, pos[int(g)]) for a, g in enumerate(element_dofs(e + 1)[e]) if int(g) in pos]
    return np.array([a for a, _ in pairs], dtype=int), np.array([i for _, i in pairs], dtype=int)


def scatter(blocks: np.ndarray, ndof: int) -> sps.csr_matrix:
    """Sum (n_el, 10, 10) element blocks into an ndof x ndof CSR matrix (vectorized COO).

    Only the block positions that are nonzero in some element are scattered (torsion blocks
    have 4 of 100, the eccentricity coupling none when eps = 0)."""
    idx = element_dofs(blocks.shape[0])
    a, b = np.nonzero(np.abs(blocks).max(axis=0))
    if len(a) == 0:
        return sps.csr_matrix((ndof, ndof))
    rows = idx[:, a].ravel()
    cols = idx[:, b].ravel()
    return sps.csr_matrix((blocks[:, a, b].ravel(), (rows, cols)), shape=(ndof, ndof))


def _point(ndof: int, entries: list[tuple[int, int, float]]) -> sps.csr_matrix:
    if not entries:
        return sps.csr_matrix((ndof, ndof))
    r, c, v = zip(*entries, strict=True)
    return sps.csr_matrix((v, (r, c)), shape=(ndof, ndof))


def assemble_elements(mats: dict[str, np.ndarray], rotor: Rotor, disc: Discretization) -> System:
    """Global system from evaluated element matrices plus disks, bearings and supports."""
    n_nodes = disc.n_elements + 1
    ndof = NDN * n_nodes
    M = scatter(mats["Mt"] + mats["Mr"] + mats["Mphi"], ndof)
    K = scatter(mats["Ke"] + mats["Ks"] + mats["Kphi"], ndof)
    G = scatter(mats["G"], ndof)
    Me_cos = scatter(mats["Me_cos"], ndof)
    Me_sin = scatter(mats["Me_sin"], ndof)
    md, gd, kb, cb = [], [], [], []
    for d in rotor.disk:
        i = dof_index(d.node, 0)
        md += [(i, i, d.mass), (i + 1, i + 1, d.mass), (i + 2, i + 2, d.Id), (i + 3, i + 3, d.Id), (i + 4, i + 4, d.Ip)]
        gd += [(i + 2, i + 3, d.Ip), (i + 3, i + 2, -d.Ip)]
    for b in rotor.bearing:
        i = dof_index(b.node, 0)
        kb += [(i, i, b.kyy), (i, i + 1, b.kyz), (i + 1, i, b.kzy), (i + 1, i + 1, b.kzz)]
        cb += [(i, i, b.cyy), (i, i + 1, b.cyz), (i + 1, i, b.czy), (i + 1, i + 1, b.czz)]
    fixed = sorted({dof_index(s.node, name) for s in rotor.support for name in s.dofs})
    free = np.setdiff1d(np.arange(ndof), fixed)
    return System(
        M=(M + _point(ndof, md)).tocsr(), G=(G + _point(ndof, gd)).tocsr(),
        K=(K + _point(ndof, kb)).tocsr(), C=_point(ndof, cb), Me_cos=Me_cos, Me_sin=Me_sin,
        free=free, n_nodes=n_nodes, speed=rotor.speed, disc=disc,
    )  # fmt: skip


def assemble_system(rotor: Rotor, crack_angle_offset: float = 0.0) -> System:
    """Assemble the rotor; `crack_angle_offset` [deg] turns every crack (rotating-crack models)."""
    disc = discretize(rotor)
    params = disc.params
    if crack_angle_offset and disc.crack_element:
        params = params.copy()
        params[list(disc.crack_element), 11] += np.deg2rad(crack_angle_offset)
        disc = replace(disc, params=params)
    return assemble_elements(element_batch(params), rotor, disc)


def assemble(rotor: Rotor) -> tuple[sps.csr_matrix, sps.csr_matrix, sps.csr_matrix, sps.csr_matrix]:
    """(M, G, K, C) sparse, all DOFs (SPEC §4). Rigid supports: see `assemble_system`."""
    s = assemble_system(rotor)
    return s.M, s.G, s.K, s.C
