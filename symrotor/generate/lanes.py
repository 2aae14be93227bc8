"""Straight-line C that evaluates a CasADi SX Function for several elements at once.

CasADi's own code generator writes scalar code: one element per call, at about one
arithmetic operation per cycle. Here the same algorithm (the Function's instruction list,
after CasADi's CSE and work-variable allocation) is printed with every work variable a GCC
vector of `LANES` doubles, so that each instruction evaluates `LANES` elements (SIMD across
elements: SSE2 pairs on any x86-64, wider where the compiler targets it). Inputs are
gathered from `LANES` parameter rows. Only the structurally nonzero outputs (fewer than half
of the dense 10x10 entries) are computed and stored, in the sparse layout of
`structural_nonzeros`; the dense entry point scatters them into a zero-filled buffer. Only the operations that occur in the element are supported;
any other makes generation fail loudly.
"""

from __future__ import annotations

import casadi as ca

LANES = 4

_BINARY = {ca.OP_ADD: "+", ca.OP_SUB: "-", ca.OP_MUL: "*", ca.OP_DIV: "/"}
_UNARY = {ca.OP_NEG: "-{0}", ca.OP_SQ: "{0} * {0}", ca.OP_TWICE: "{0} + {0}", ca.OP_ASSIGN: "{0}"}
_LANEWISE = {ca.OP_COS: "cos", ca.OP_SIN: "sin", ca.OP_SQRT: "sqrt", ca.OP_LOG: "log", ca.OP_EXP: "exp"}


def _const(value: float) -> str:
    return repr(float(value))


def structural_nonzeros(f: ca.Function) -> list[tuple[int, int]]:
    """(output, nonzero index) of every output entry that is not the constant 0 in f's
    instruction list, sorted: the sparse output layout (the derivation's own zeros)."""
    zero: set[int] = set()  # work variables that hold the constant 0
    out = []
    for k in range(f.n_instructions()):
        op, a, o = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_OUTPUT:
            if a[0] not in zero:
                out.append((o[0], o[1]))
            continue
        zero.discard(o[0])
        if op == ca.OP_CONST and f.instruction_constant(k) == 0.0:
            zero.add(o[0])
    return sorted(out)


def lanes_body(f: ca.Function, n_params: int) -> list[str]:
    """C statements of f over vectors `w0..` of type symrotor_v: inputs from
    `p[l * n_params + k]`, the structurally nonzero outputs (`structural_nonzeros`, in its order)
    to `o[s * ld + l]` for lane l (slot-major, leading dimension ld); structural zeros are not
    written."""
    if any(f.nnz_in(i) != 1 for i in range(f.n_in())):
        raise NotImplementedError("lane code needs scalar inputs")
    slot = {entry: s for s, entry in enumerate(structural_nonzeros(f))}
    lines = []
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        a = f.instruction_input(k)
        o = f.instruction_output(k)
        if op == ca.OP_OUTPUT and (o[0], o[1]) not in slot:
            continue  # structurally zero entry: not in the sparse layout
        if op == ca.OP_INPUT:
            lines.append(f"for (l = 0; l < SYMROTOR_LANES; ++l) w{o[0]}[l] = p[l * {n_params} + {a[0]}];")
        elif op == ca.OP_OUTPUT:
            s = slot[(o[0], o[1])]
            lines.append(f"for (l = 0; l < SYMROTOR_LANES; ++l) o[{s} * ld + l] = w{a[0]}[l];")
        elif op == ca.OP_CONST:
            lines.append(f"w{o[0]} = symrotor_zero + {_const(f.instruction_constant(k))};")
        elif op in _BINARY:
            lines.append(f"w{o[0]} = w{a[0]} {_BINARY[op]} w{a[1]};")
        elif op in _UNARY:
            lines.append(f"w{o[0]} = " + _UNARY[op].format(f"w{a[0]}") + ";")
        elif op in _LANEWISE:
            lines.append(f"for (l = 0; l < SYMROTOR_LANES; ++l) w{o[0]}[l] = {_LANEWISE[op]}(w{a[0]}[l]);")
        else:
            names = {getattr(ca, n): n for n in dir(ca) if n.startswith("OP_")}
            raise NotImplementedError(f"lane code for CasADi operation {names.get(op, op)}")
    return lines


def work_size(f: ca.Function) -> int:
    """Number of work variables: every one is written by some instruction before it is read."""
    return 1 + max(f.instruction_output(k)[0] for k in range(f.n_instructions()) if f.instruction_id(k) != ca.OP_OUTPUT)


__all__ = ["LANES", "lanes_body", "structural_nonzeros", "work_size"]
