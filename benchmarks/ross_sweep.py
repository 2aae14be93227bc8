"""The crack sweep's scenarios one by one through ROSS (run with an interpreter that has ross).

    python benchmarks/ross_sweep.py SCENARIOS.json
SCENARIOS.json: {"rotor": TOML, "speed": W, "n_modes": n, "scenarios": [{"element": e,
"E_factor": f}, ...]}. ROSS has no cracked element, so each scenario is the rotor with the
cracked element's modulus scaled by f = 1 / (1 + c E I / l) (shear modulus kept), the element whose bending
flexibility l / (E I) gains the crack's compliance c (computed by symrotor) - isotropic, where
symrotor's open crack softens one bending plane only. Each scenario builds a ross.Rotor and
runs run_modal, as a ROSS user would. Prints JSON {"version", "seconds", "frequencies"}.
"""

from __future__ import annotations

import copy
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ross_reference import lateral_modes, parts  # noqa: E402


def main() -> int:
    import ross as rs

    job = json.loads(Path(sys.argv[1]).read_text())
    shaft, disks, bearings = parts(job["rotor"])
    freqs = []
    t0 = time.perf_counter()
    for sc in job["scenarios"]:
        e = shaft[sc["element"]]
        m = e.material
        soft = rs.Material(name="cracked", rho=m.rho, E=m.E * sc["E_factor"], G_s=m.G_s)
        el = rs.ShaftElement(
            L=e.L,
            idl=e.idl,
            odl=e.odl,
            idr=e.idr,
            odr=e.odr,
            material=soft,
            shear_effects=True,
            rotary_inertia=True,
            gyroscopic=True,
        )
        elements = copy.copy(shaft)
        elements[sc["element"]] = el
        rotor = rs.Rotor(elements, disks, bearings)
        freqs.append([m["frequency"] for m in lateral_modes(rotor, job["speed"], job["n_modes"])])
    seconds = time.perf_counter() - t0
    print(json.dumps({"version": rs.__version__, "seconds": seconds, "frequencies": freqs}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
