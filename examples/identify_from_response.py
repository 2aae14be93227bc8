"""Worked example of docs/detection.md: identify a crack from a noisy measured response.

    python examples/identify_from_response.py [OUT.png]

The "measurement" is the 5.2 simply supported shaft with the crack of Figs 5-6 (x = 0.3 m,
a/D = 0.5, angle 0) under a 1 kN step at node 5, at nodes 4 and 9 in v and w, with 1 % noise.
"""

from __future__ import annotations

import sys
from pathlib import Path

from symrotor.detect.identify import identification_figure, identify, synthetic_response
from symrotor.io import save_figure
from symrotor.model import Crack, load_rotor
from symrotor.transient import parse_load

HERE = Path(__file__).resolve().parent


def main(out: str = "identify_response.png") -> int:
    rotor = load_rotor(HERE / "ex52_ss_uncracked.toml")
    loads = [parse_load("step:5:v:1000", rotor)]
    channels = [(4, "v"), (4, "w"), (9, "v"), (9, "w")]
    meas = synthetic_response(rotor, Crack(0.3, 0.5, 0.0), loads, channels, 0.004, 2e-5, noise=0.01, seed=0)
    res = identify(rotor, meas, noise=0.01, n_starts=3)
    c, u = res.crack, res.uncertainty
    print(
        f"x = {c['x']:.4f} +- {u['x']:.4f} m, a/D = {c['depth']:.4f} +- {u['depth']:.4f}, "
        f"angle = {c['angle']:.2f} +- {u['angle']:.2f} deg (mod 180); residual {res.residual:.2e}, "
        f"uncracked {res.uncracked_residual:.2e}; identifiable: {res.identifiable}"
    )
    save_figure(identification_figure(rotor, meas, res), out)
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
