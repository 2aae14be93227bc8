"""Crack identification: a crack is estimated from noisy "measured" frequencies of the
cantilever at two speeds (IPOPT, several starts), with its uncertainty.

    python examples/gallery/identify_crack.py [OUT_FOLDER]
"""

from __future__ import annotations

import sys
from pathlib import Path

import symrotor
from symrotor.detect.identify import identification_figure, synthetic
from symrotor.io import save_figure
from symrotor.model import Crack
from symrotor.paths import example


def main(out: Path) -> dict:
    rotor = symrotor.load_rotor(example("ex52_cantilever_uncracked.toml"))
    truth = Crack(0.42, 0.35)
    meas = synthetic(rotor, truth, [0.0, 3000.0], 6, noise=1e-4, seed=1)
    res = symrotor.identify(rotor, meas, noise=1e-4, n_starts=2)
    save_figure(identification_figure(rotor, meas, res), out / "identify_crack.png")
    c, u = res.crack, res.uncertainty
    rows = [
        {"parameter": "x [m]", "true": truth.x, "estimate": c["x"], "1 sigma": u["x"]},
        {"parameter": "depth a/D [-]", "true": truth.depth, "estimate": c["depth"], "1 sigma": u["depth"]},
    ]
    return {"table": rows, "images": ["identify_crack.png"]}


if __name__ == "__main__":
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    print(main(folder)["table"])
