"""From ROSS to symrotor: ROSS's `rotor_example()` as ROSS saved it is read without ROSS,
given damped fluid-film bearings, its weight and a crack that turns with the shaft; then its
Campbell diagram marks the 2X crossings where the crack excites the rotor (and, above about
220 rad/s, the oil whip of its plain bearings: the first forward mode's log decrement goes
negative), a run-up through half the first critical speed shows the 2X resonance, and the
Level I screening at 200 rad/s says how much cross-coupling the rotor takes.

    python examples/gallery/from_ross.py [OUT_FOLDER]

The steps, as a ROSS user would take them:
1. `read_ross_file` (or `symrotor convert ross.toml --out rotor.toml`): shaft, disks and
   bearings come across, ROSS's y becoming symrotor's Z.
2. The rotor is a frozen dataclass: `dataclasses.replace` it with cylindrical fluid-film
   bearings (`FluidFilm`: geometry, oil, load), gravity and a `Crack` (depth a/D, turning,
   breathing by the cosine law of the weight's bending).
3. `campbell` with the 2X line; `response` over a speed profile (its error estimated) and
   `order_track` of the run-up; `level1` at the operating speed.
4. Identification of a crack from measured frequencies: the next example, identify_crack.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

import symrotor
from symrotor.model import Bearing, Crack, FluidFilm
from symrotor.model.ross import read_ross_file
from symrotor.signals.spectrum import order_track
from symrotor.transient.speed import SpeedProfile

SAVED = Path(__file__).resolve().parent.parent / "ross" / "rotor_example.toml"  # rs.rotor_example().save(...)


def main(out: Path) -> dict:
    ross = read_ross_file(SAVED)
    film = FluidFilm(diameter=0.05, length=0.02, clearance=6e-5, viscosity=0.03, load=380.0, theory="finite")
    speeds = tuple(np.linspace(40.0, 400.0, 10))
    bearings = tuple(Bearing(b.node, speeds=speeds, film=film) for b in ross.bearing)
    rotor = replace(
        ross,
        speed=200.0,
        gravity=(-9.81, 0.0),
        bearing=bearings,
        crack=(Crack(0.75, 0.3, frame="rotating", breathing="cosine"),),
    )
    modes = symrotor.modal(rotor, 200.0, 4, crack_state="open").modes
    cb = symrotor.campbell(rotor, np.linspace(40.0, 400.0, 19), n_modes=4, crack_state="open")
    cb.plot(out / "ross_campbell.png", title="ROSS rotor_example with a turning crack: Campbell")
    t_end = 3.0
    run = symrotor.response(rotor, [], t_end, 1e-3, "full", speed_profile=(40.0, 160.0), start="static")
    track = order_track(run.t, run.series(4, "v"), SpeedProfile(40.0, 160.0, float(run.t[-1])), 3, revolutions=4)
    track.plot(out / "ross_runup_orders.png")
    screen = symrotor.level1(rotor, 200.0, crack_state="open")
    rows = [
        {
            "quantity": "first forward whirl at 200 rad/s [rad/s] (the journals' film modes left out)",
            "value": min(m.frequency for m in modes if m.whirl == "forward" and m.damping_ratio < 0.5),
        },
        {
            "quantity": "2X peak of the run-up at [rad/s]",
            "value": float(track.speed[int(np.argmax(track.amplitude[:, 1]))]),
        },
        {
            "quantity": "run-up step error estimate (full order, tol 1 %)",
            "value": run.notes["integrator"]["step_error_estimate"],
        },
        {"quantity": "Level I: Q0 [N/m]", "value": screen.q0},
    ]
    return {"table": rows, "images": ["ross_campbell.png", "ross_runup_orders.png"]}


if __name__ == "__main__":
    folder = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    print(main(folder)["table"])
