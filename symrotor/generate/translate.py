"""A small SymPy -> CasADi SX translator (integer powers become products)."""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca
import sympy as sp


def _power(base: ca.SX, n: int) -> ca.SX:
    """base**n for integer n >= 1 by repeated squaring."""
    result = None
    sq = base
    while n:
        if n & 1:
            result = sq if result is None else result * sq
        n >>= 1
        if n:
            sq = sq * sq
    return result


class Translator:
    """Translate SymPy expressions into SX, memoized on sub-expressions (keeps sharing)."""

    def __init__(self, env: Mapping[sp.Symbol, ca.SX]):
        self.env = dict(env)
        self.memo: dict[sp.Basic, ca.SX] = {}

    def __call__(self, e: sp.Basic) -> ca.SX:
        if e in self.memo:
            return self.memo[e]
        out = self._tr(e)
        self.memo[e] = out
        return out

    def _tr(self, e: sp.Basic) -> ca.SX:
        if e.is_Symbol:
            if e not in self.env:
                raise KeyError(f"symbol {e} has no SX value")
            return self.env[e]
        if e.is_Number or e is sp.pi:
            return ca.SX(float(e))
        if e.is_Add:
            args = [self(a) for a in e.args]
            out = args[0]
            for a in args[1:]:
                out = out + a
            return out
        if e.is_Mul:
            num, den = [], []
            for a in e.args:
                if a.is_Pow and a.exp.is_Integer and a.exp < 0:
                    den.append(self(a.base) if a.exp == -1 else _power(self(a.base), int(-a.exp)))
                else:
                    num.append(self(a))
            out = num[0] if num else ca.SX(1.0)
            for a in num[1:]:
                out = out * a
            if den:
                d = den[0]
                for a in den[1:]:
                    d = d * a
                out = out / d
            return out
        if e.is_Pow:
            b, x = e.args
            if x.is_Integer:
                n = int(x)
                if n == 0:
                    return ca.SX(1.0)
                p = _power(self(b), abs(n))
                return p if n > 0 else 1 / p
            if x == sp.Rational(1, 2):
                return ca.sqrt(self(b))
            if x == sp.Rational(-1, 2):
                return 1 / ca.sqrt(self(b))
            return self(b) ** self(x)
        if isinstance(e, sp.cos):
            return ca.cos(self(e.args[0]))
        if isinstance(e, sp.sin):
            return ca.sin(self(e.args[0]))
        raise NotImplementedError(f"cannot translate {type(e).__name__}: {e}")
