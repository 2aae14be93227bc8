"""The uniform simply supported shaft (example 5.1): bending frequencies beside the
Euler-Bernoulli closed form k^2 sqrt(EI / rho A) (shear and rotary inertia put the Timoshenko
values a little below it, more so for the higher modes), and its mode shapes.

    python examples/gallery/uniform_shaft.py [OUT_FOLDER]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import symrotor
from symrotor.paths import example


def main(out: Path) -> dict:
    rotor = symrotor.load_rotor(example("ex51_uniform_ss.toml"))
    res = symrotor.modal(rotor, speed=0.0, n_modes=8)
    # Euler-Bernoulli reference k^2 sqrt(EI / rho A), k = n pi / L (Timoshenko lies a little below)
    mat = next(iter(rotor.materials.values()))
    d, L = rotor.shaft[0].outer_diameter[0], rotor.length
    ei, rho_a = mat.E * np.pi * d**4 / 64, mat.rho * np.pi * d**2 / 4
    bending = [m.frequency for m in res.modes if m.whirl != "torsional"][0::2][:3]
    rows = [
        {"mode": n, "symrotor [rad/s]": f, "Euler-Bernoulli [rad/s]": (n * np.pi / L) ** 2 * np.sqrt(ei / rho_a)}
        for n, f in enumerate(bending, 1)
    ]
    res.plot(out / "uniform_shaft.png", n=4, title="Uniform simply supported shaft: mode shapes")
    return {"table": rows, "images": ["uniform_shaft.png"]}


if __name__ == "__main__":
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    print(main(folder)["table"])
