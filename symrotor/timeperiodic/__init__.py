"""Stage 8 — the time-periodic rotor (turning or breathing crack, eccentricity, unbalance at a
constant speed): periodic steady states by shooting or harmonic balance (`steady_state`,
`harmonic_balance`) and their stability by Floquet multipliers (`floquet`). Built on the
time-varying system and the Gauss-Legendre steps of `transient`."""
