"""The cracked tapered cantilever (example 5.2): the crack lowers the frequencies and raises
the static deflection; the tip deflection against the unit-load integral
delta = int P (L - x)^2 / (E I(x)) dx + int P / (kappa G A(x)) dx + c P (L - x_c)^2.

    python examples/gallery/cracked_cantilever.py [OUT_FOLDER]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.integrate import quad

import symrotor
from symrotor.analysis.static import static
from symrotor.kernels import shear_coefficient
from symrotor.laws.compliance import crack_compliance
from symrotor.paths import example


def main(out: Path) -> dict:
    import matplotlib.pyplot as plt

    healthy = symrotor.load_rotor(example("ex52_cantilever_uncracked.toml"))
    cracked = symrotor.load_rotor(example("ex52_cantilever_cracked.toml"))
    tip, P = healthy.n_nodes, 100.0
    u0 = static(healthy, [(tip, "v", P)]).displacement[:, 0]
    u1 = static(cracked, [(tip, "v", P)]).displacement[:, 0]
    seg, crack = cracked.shaft[0], cracked.crack[0]
    mat = cracked.materials[seg.material]
    L, E, G = cracked.length, mat.E, mat.shear_modulus
    nu = E / (2 * G) - 1

    def D(x: float) -> float:  # linear taper [m]
        return seg.outer_diameter[0] + (seg.outer_diameter[1] - seg.outer_diameter[0]) * x / L

    kappa = float(shear_coefficient(nu, seg.outer_diameter[0]))  # Cowper's: the same for every solid circle
    bend = quad(lambda x: P * (L - x) ** 2 / (E * np.pi * D(x) ** 4 / 64), 0, L, epsabs=0, epsrel=1e-13)[0]
    shear = quad(lambda x: P / (kappa * G * np.pi * D(x) ** 2 / 4), 0, L, epsabs=0, epsrel=1e-13)[0]
    closed = bend + shear + crack_compliance(crack.depth, D(crack.x), E, nu) * P * (L - crack.x) ** 2
    f0 = symrotor.modal(healthy, 0.0, 4).frequencies[:4]
    f1 = symrotor.modal(cracked, 0.0, 4).frequencies[:4]
    x = symrotor.modal(healthy, 0.0, 1).nodes
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(x, u0 * 1e3, "-o", ms=3, label="uncracked")
    ax.plot(x, u1 * 1e3, "-s", ms=3, label=f"crack a/D = {crack.depth:g} at x = {crack.x:g} m")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("deflection v [mm]")
    ax.set_title(f"Cantilever under {P:g} N at the tip")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.savefig(out / "cracked_cantilever.png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    rows = [
        {
            "quantity": "tip deflection [m]",
            "symrotor": float(u1[-1]),
            "unit-load integral": float(closed),
            "difference [%]": 100 * float(u1[-1] / closed - 1),
        }
    ]
    rows += [
        {"quantity": f"frequency {k + 1} [rad/s]", "uncracked": float(a), "cracked": float(b)}
        for k, (a, b) in enumerate(zip(f0, f1, strict=True))
    ]
    return {"table": rows, "images": ["cracked_cantilever.png"]}


if __name__ == "__main__":
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    print(main(folder)["table"])
