"""One large model in a fresh process: assembly, then a static solve (or a modal analysis),
with the peak resident memory. Usage: python scale_run.py N [static|modal]; prints one JSON line."""

from __future__ import annotations

import json
import resource
import sys
import time
import warnings

import numpy as np


def main(n: int, what: str) -> dict:
    from symrotor.assembly import assemble_system
    from symrotor.verify import ss_shaft

    warnings.simplefilter("ignore")
    rotor = ss_shaft(n)
    t = time.perf_counter()
    system = assemble_system(rotor)
    out = {"n_elements": n, "assembly_s": time.perf_counter() - t}
    t = time.perf_counter()
    if what == "static":
        from symrotor.analysis.static import solve_static

        q = np.zeros(system.ndof)
        q[5 * (n // 2)] = 1.0  # unit force at mid-span, v
        out["midspan_deflection_m"] = float(solve_static(system, q)[5 * (n // 2)])
        # closed form, simply supported Timoshenko beam, central unit load: L^3/(48 E I) + L/(4 k G A)
        L, d, E, nu = 1.27, 0.1016, 2.068e11, 0.3
        I, A, k = np.pi * d**4 / 64, np.pi * d**2 / 4, 6 * (1 + nu) / (7 + 6 * nu)
        closed = L**3 / (48 * E * I) + L / (4 * k * E / (2 * (1 + nu)) * A)
        out["closed_form_m"] = closed
        out["relative_error"] = abs(out["midspan_deflection_m"] - closed) / closed
    elif what == "modal":
        from symrotor.analysis.modal import eigen
        from symrotor.verify import timoshenko_ss_frequency

        out["lowest_rad_s"] = float(abs(eigen(system, 0.0, 10, left=False).lam[0]))
        E, nu = 2.068e11, 0.3
        closed = timoshenko_ss_frequency(1, 1.27, E, E / (2 * (1 + nu)), 7833.0, 0.1016, 6 * (1 + nu) / (7 + 6 * nu))
        out["closed_form_rad_s"] = closed
        out["relative_error"] = abs(out["lowest_rad_s"] - closed) / closed
    out[f"{what}_s"] = time.perf_counter() - t
    out["peak_GB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
    return out


if __name__ == "__main__":
    from symrotor.threads import without_hugepages

    with without_hugepages():  # as symrotor's public calls run (this one calls inside them)
        print(json.dumps(main(int(sys.argv[1]), sys.argv[2] if len(sys.argv) > 2 else "static")))
