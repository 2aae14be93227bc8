"""Global CSR matrices of a chain of two-node shaft elements, straight from the kernel's sparse
output layout.

Element e joins nodes e and e + 1, so global row 5 i + d (node i, DOF d) receives the entries
of element i - 1 at local row 5 + d and of element i at local row d, and its columns lie in
the three nodes i - 1, i, i + 1: offsets u = 0..14 from DOF 5 (i - 1). The row's pattern is
the same for every interior node, so the CSR arrays are written node by node from a template
(`RowTemplate`), in order, with no COO stage, no sort and no duplicate summation: the value
of template entry t at node i is the sum of the kernel entries listed for it, of element
i - 1 (`prev`) and of element i (`cur`). The kernel is evaluated once per chunk of elements
for every matrix; memory is the CSR arrays (12 bytes per entry) and one chunk of kernel
output, time linear in the number of elements.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sps

from symrotor.spec import NDN

CHUNK = 2048  # elements per kernel call (448 doubles each: 7 MB of kernel output per chunk)


@dataclass(frozen=True)
class RowTemplate:
    """The CSR pattern of one node's NDN rows for one global matrix."""

    offset: np.ndarray  # (T,) column offset u from DOF NDN (i - 1); rows in order, columns sorted
    row: np.ndarray  # (T,) the node's row d
    prev: np.ndarray  # (layers, T) kernel slots of element i - 1 summed into the entry (NSP: none)
    cur: np.ndarray  # (layers, T) kernel slots of element i (NSP: none)

    @staticmethod
    def of(slots: np.ndarray, row: np.ndarray, col: np.ndarray, nsp: int) -> RowTemplate:
        """The template of the matrix summing kernel entries `slots` (those nonzero somewhere),
        with local (row, col) of every kernel entry; made once per pattern (`_TEMPLATES`: the
        same few for every rotor, and building one is a Python loop over the slots, a third
        of a small model's assembly)."""
        key = (np.asarray(slots).tobytes(), row.tobytes(), col.tobytes(), nsp)
        if key not in _TEMPLATES:
            _TEMPLATES[key] = RowTemplate._made(slots, row, col, nsp)
        return _TEMPLATES[key]

    @staticmethod
    def _made(slots: np.ndarray, row: np.ndarray, col: np.ndarray, nsp: int) -> RowTemplate:
        prev: dict[tuple[int, int], list[int]] = {}
        cur: dict[tuple[int, int], list[int]] = {}
        for s in slots:
            a, b = int(row[s]), int(col[s])
            if a >= NDN:  # element i - 1, local row 5 + d: column 5 (i - 1) + b
                prev.setdefault((a - NDN, b), []).append(int(s))
            else:  # element i, local row d: column 5 i + b
                cur.setdefault((a, NDN + b), []).append(int(s))
        keys = sorted(set(prev) | set(cur))
        layers = max([len(v) for v in (*prev.values(), *cur.values())], default=1)

        def table(src: dict) -> np.ndarray:
            out = np.full((layers, len(keys)), nsp, dtype=np.intp)
            for t, k in enumerate(keys):
                for m, s in enumerate(src.get(k, [])):
                    out[m, t] = s
            return out

        arrays = (
            np.array([u for _, u in keys], dtype=np.int64),
            np.array([d for d, _ in keys], dtype=np.int64),
            table(prev),
            table(cur),
        )
        for a in arrays:  # shared by every assembly that meets the pattern
            a.flags.writeable = False
        return RowTemplate(*arrays)

    def present(self, nsp: int, first: bool, last: bool) -> np.ndarray:
        """Entries present at a node: the first has no element i - 1, the last no element i."""
        has_prev = (self.prev != nsp).any(axis=0) & (not first)
        has_cur = (self.cur != nsp).any(axis=0) & (not last)
        return np.flatnonzero(has_prev | has_cur)

    def values(self, Wx: np.ndarray) -> np.ndarray:
        """(T, n) entry values of n consecutive nodes from Wx (NSP + 1, n + 1): column c holds
        the kernel entries of the element before node c's, row NSP zeros."""
        out = np.zeros((len(self.offset), Wx.shape[1] - 1))
        for m in range(self.prev.shape[0]):
            out += Wx[self.prev[m], :-1]
            out += Wx[self.cur[m], 1:]
        return out


_TEMPLATES: dict[tuple, RowTemplate] = {}  # by (slots, row, col, nsp); templates are read only


class _Csr:
    """The CSR arrays of one matrix over the chain, filled chunk by chunk."""

    def __init__(self, tpl: RowTemplate, nsp: int, n_el: int, ndof: int):
        self.tpl, self.n_nodes = tpl, n_el + 1
        T = len(tpl.offset)
        self.head = tpl.present(nsp, first=True, last=False)
        self.tail = tpl.present(nsp, first=False, last=True)
        nnz = len(self.head) + (self.n_nodes - 2) * T + len(self.tail)
        self.index_type = np.int32 if ndof < 2**31 and nnz < 2**31 else np.int64
        self.data = np.empty(nnz)
        self.indices = np.empty(nnz, dtype=self.index_type)
        body = slice(len(self.head), len(self.head) + (self.n_nodes - 2) * T)
        self.D = self.data[body].reshape(self.n_nodes - 2, T)  # views, written in place
        self.J = self.indices[body].reshape(self.n_nodes - 2, T)

    def fill(self, e0: int, Wx: np.ndarray) -> None:
        """Nodes e0 .. e0 + n - 1 from the chunk of elements e0 .. e0 + n - 1 (and e0 - 1)."""
        tpl, n = self.tpl, Wx.shape[1] - 1
        vals = tpl.values(Wx)  # (T, n): node e0 + c
        start = 0
        if e0 == 0:  # node 0: element 0 only
            k = len(self.head)
            self.data[:k] = vals[self.head, 0]
            self.indices[:k] = tpl.offset[self.head] - NDN
            start = 1
        lo, hi = e0 + start, e0 + n  # interior nodes 1 .. n_nodes - 2
        if hi > lo:
            self.D[lo - 1 : hi - 1] = vals[:, start:].T
            self.J[lo - 1 : hi - 1] = NDN * (np.arange(lo, hi)[:, None] - 1) + tpl.offset[None, :]

    def finish(self, last: np.ndarray, ndof: int) -> sps.csr_matrix:
        """The last node from the last element's entries `last` (NSP + 1,), and the matrix."""
        tpl, k = self.tpl, len(self.tail)
        self.data[len(self.data) - k :] = sum(last[tpl.prev[m, self.tail]] for m in range(tpl.prev.shape[0]))
        self.indices[len(self.data) - k :] = NDN * (self.n_nodes - 2) + tpl.offset[self.tail]
        counts = np.zeros((self.n_nodes, NDN), dtype=np.int64)
        np.add.at(counts[0], tpl.row[self.head], 1)
        counts[1:-1] = np.bincount(tpl.row, minlength=NDN)[None, :]
        np.add.at(counts[-1], tpl.row[self.tail], 1)
        indptr = np.concatenate([[0], np.cumsum(counts.ravel())]).astype(self.index_type)
        return sps.csr_matrix((self.data, self.indices, indptr), shape=(ndof, ndof))


class ElementSource:
    """Kernel output of the chain's elements, `chunk` elements at a time, into one buffer that
    is reused (a fresh array per chunk cost more in page faults than the kernel's arithmetic;
    a chunk that stays in cache is 3x faster than one that does not). `fill(e0, e1, out)`
    writes elements e0..e1 - 1 into out (e1 - e0, NSP), element-major as the kernel does."""

    def __init__(self, fill: Callable[[int, int, np.ndarray], None], nsp: int, n_el: int, chunk: int = CHUNK):
        self.fill, self.nsp, self.n_el, self.chunk = fill, nsp, n_el, max(1, chunk)
        self._buffer = np.empty((min(self.chunk, max(n_el, 1)), nsp))  # element-major, reused
        self._held: tuple[int, int] | None = None  # the elements the buffer holds

    def ranges(self) -> Iterator[tuple[int, int]]:
        for e0 in range(0, self.n_el, self.chunk):
            yield e0, min(self.n_el, e0 + self.chunk)

    def nonzero_slots(self) -> np.ndarray:
        """(NSP,) True where some element's entry is nonzero (one pass over the chunks)."""
        out = np.zeros(self.nsp, bool)
        for e0, e1 in self.ranges():
            out |= (self._chunk(e0, e1) != 0).any(axis=0)
        return out

    def into(self, Wx: np.ndarray, e0: int, e1: int) -> None:
        """Elements e0..e1 - 1 into Wx[:NSP, 1 : 1 + e1 - e0]."""
        Wx[: self.nsp, 1 : 1 + e1 - e0] = self._chunk(e0, e1).T

    def _chunk(self, e0: int, e1: int) -> np.ndarray:
        """The buffer holding elements e0..e1 - 1 (evaluated unless it holds them already: the
        one chunk of a small model is evaluated once for both passes)."""
        if self._held != (e0, e1):
            self.fill(e0, e1, self._buffer[: e1 - e0])
            self._held = (e0, e1)
        return self._buffer[: e1 - e0]


def chain_matrices(
    source: ElementSource, groups: dict[str, np.ndarray], row: np.ndarray, col: np.ndarray
) -> dict[str, sps.csr_matrix]:
    """Global CSR matrices over the chain of `source.n_el` elements, one per group: {name: the
    kernel slots summed into it (those nonzero in some element)}; (row, col): local position
    of every kernel slot."""
    nsp, n_el = source.nsp, source.n_el
    ndof = NDN * (n_el + 1)
    out = {g: sps.csr_matrix((ndof, ndof)) for g, s in groups.items() if len(s) == 0 or n_el == 0}
    builders = {g: _Csr(RowTemplate.of(s, row, col, nsp), nsp, n_el, ndof) for g, s in groups.items() if g not in out}
    if not builders:
        return out
    width = min(source.chunk, n_el)
    Wx = np.zeros((nsp + 1, width + 1))  # column 0: the element before the chunk; row NSP: zeros
    for e0, e1 in source.ranges():
        n = e1 - e0
        source.into(Wx, e0, e1)
        view = Wx[:, : n + 1]
        for b in builders.values():
            b.fill(e0, view)
        Wx[:, 0] = Wx[:, n]  # the chunk's last element precedes the next chunk
    return {**out, **{g: b.finish(Wx[:, 0], ndof) for g, b in builders.items()}}
