"""Stage 2 — code generation: SymPy element -> CSE -> CasADi SX -> C source and serialized functions."""
