"""A data format for derived matrices: JSON of a shared expression graph, no code.

The derivation cache stores the element's blocks with this codec instead of pickle, so a
planted cache file can at worst fail to decode (and be derived again); it can never run code.
Only the node types the derivation produces are accepted (sums, products, integer powers,
rationals and the derivation's own symbols, found by name); anything else is a `CodecError`.

Layout: {"format": 1, "nodes": [node, ...], "blocks": {name: [rows, cols, [node ids]]}} where
a node is ["s", name] | ["q", p, q] | ["+", ids...] | ["*", ids...] | ["^", base, exponent],
children always before their parents, so a subexpression shared by many entries is one node.
"""

from __future__ import annotations

import json
from collections.abc import Mapping

import sympy as sp

from symrotor.errors import CodecError

FORMAT = 1


def encode(blocks: Mapping[str, sp.Matrix]) -> str:
    """JSON text of `blocks` (name -> SymPy matrix over sums, products, powers, rationals)."""
    nodes: list[list] = []
    index: dict[sp.Basic, int] = {}

    def node(e: sp.Basic) -> int:
        if e in index:
            return index[e]
        if isinstance(e, sp.Symbol):
            item: list = ["s", e.name]
        elif isinstance(e, sp.Rational):
            item = ["q", int(e.p), int(e.q)]
        elif isinstance(e, (sp.Add, sp.Mul)):
            item = ["+" if isinstance(e, sp.Add) else "*", *(node(a) for a in e.args)]
        elif isinstance(e, sp.Pow):
            item = ["^", node(e.base), node(e.exp)]
        else:
            raise CodecError(f"cannot store a {type(e).__name__} node")
        index[e] = len(nodes)
        nodes.append(item)
        return index[e]

    out = {name: [m.rows, m.cols, [node(sp.sympify(x)) for x in m]] for name, m in blocks.items()}
    return json.dumps({"format": FORMAT, "nodes": nodes, "blocks": out}, separators=(",", ":"))


def decode(text: str, symbols: Mapping[str, sp.Symbol]) -> dict[str, sp.Matrix]:
    """The blocks stored by `encode`; symbols are looked up by name in `symbols` (their
    assumptions come from there, not from the file). CodecError on anything unexpected."""
    try:
        data = json.loads(text)
        if data.get("format") != FORMAT:
            raise CodecError("unknown format")
        built: list[sp.Basic] = []
        for item in data["nodes"]:
            built.append(_build(item, built, symbols))
        return {
            name: sp.Matrix(rows, cols, [built[_id(i, len(built))] for i in ids])
            for name, (rows, cols, ids) in data["blocks"].items()
        }
    except CodecError:
        raise
    except (ValueError, TypeError, KeyError, IndexError, AttributeError, RecursionError) as exc:
        raise CodecError(f"malformed derivation ({type(exc).__name__})") from None


def _id(i: object, n: int) -> int:
    if not isinstance(i, int) or isinstance(i, bool) or not 0 <= i < n:
        raise CodecError("node reference out of range")
    return i


def _build(item: list, built: list[sp.Basic], symbols: Mapping[str, sp.Symbol]) -> sp.Basic:
    tag, *args = item
    if tag == "s":
        (name,) = args
        if name not in symbols:
            raise CodecError(f"unknown symbol {name!r}")
        return symbols[name]
    if tag == "q":
        p, q = args
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in (p, q)) or q <= 0:
            raise CodecError("bad rational")
        return sp.Rational(p, q)
    children = [built[_id(a, len(built))] for a in args]
    if tag == "+":
        return sp.Add(*children)
    if tag == "*":
        return sp.Mul(*children)
    if tag == "^" and len(children) == 2:
        return sp.Pow(*children)
    raise CodecError(f"unknown node {tag!r}")
