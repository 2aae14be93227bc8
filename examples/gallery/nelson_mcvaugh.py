"""The Nelson-McVaugh rotor: Campbell diagram (1X and 2X lines, log dec in colour), critical
speeds, and the unbalance response (Bode) with its API 684 peak table.

    python examples/gallery/nelson_mcvaugh.py [OUT_FOLDER]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import symrotor
from symrotor.analysis.harmonic import unbalance_response
from symrotor.paths import example


def main(out: Path) -> dict:
    rotor = symrotor.load_rotor(example("ex53_nelson_mcvaugh_unbalance.toml"))
    cb = symrotor.campbell(rotor, np.linspace(0.0, 6000.0, 31), n_modes=6)
    cb.plot(out / "nm_campbell.png", title="Nelson-McVaugh rotor: Campbell diagram")
    ub = unbalance_response(rotor, np.linspace(200.0, 6000.0, 300), nodes=[5, 11])
    ub.plot(out / "nm_bode.png", title="Nelson-McVaugh rotor: unbalance response")
    rows = [
        {
            "node": p.node,
            "dof": p.dof,
            "peak speed [rad/s]": p.speed,
            "amplitude [m]": p.amplitude,
            "amplification factor": p.amplification_factor,
            "separation margin [%]": p.separation_margin,
        }
        for p in ub.peaks
        if p.node == 5
    ]
    return {"table": rows, "images": ["nm_campbell.png", "nm_bode.png"]}


if __name__ == "__main__":
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    print(main(folder)["table"])
