"""Time ROSS on a symrotor rotor file (run with an interpreter that has ross-rotordynamics).

    python benchmarks/ross_timing.py ROTOR.toml --speed 2000 --node 13 --t-end 0.05 --dt 1e-5
prints JSON {"version", "build", "modal", "jit_first_modal", "modal_dense", "campbell40",
"time_response"} in seconds (best of `--repeat`, warm; the JIT of the first call apart). Uses benchmarks/ross_reference.py to build the same rotor.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ross_reference import build  # noqa: E402


def best(fn, repeat: int) -> float:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return min(out)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("rotor")
    ap.add_argument("--speed", type=float, default=2000.0)
    ap.add_argument("--node", type=int, default=13)
    ap.add_argument("--t-end", type=float, default=0.05)
    ap.add_argument("--dt", type=float, default=1e-5)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip-time-response", action="store_true")
    a = ap.parse_args()
    import ross

    rotor = build(a.rotor)
    res = {"version": ross.__version__}
    res["build"] = best(lambda: build(a.rotor), a.repeat)
    # run_modal caches by arguments: the first call pays the JIT (numba), reported apart;
    # then distinct speeds are timed warm
    t0 = time.perf_counter()
    rotor.run_modal(a.speed * 0.5)
    first = time.perf_counter() - t0
    speeds = iter(a.speed * (1 + 1e-6 * np.arange(1, 3 * a.repeat + 1)))
    res["modal"] = best(lambda: rotor.run_modal(next(speeds)), a.repeat)  # default: sparse, num_modes=12 (6 pairs)
    res["jit_first_modal"] = first - res["modal"]
    res["modal_dense"] = best(lambda: rotor.run_modal(next(speeds), num_modes=12, sparse=False), a.repeat)
    rotor.run_campbell(np.linspace(0, 4000, 3), frequencies=6)  # warm
    res["campbell40"] = best(lambda: rotor.run_campbell(np.linspace(1, 4001, 40), frequencies=6), 1)
    if not a.skip_time_response:
        t = np.arange(0, a.t_end + a.dt / 2, a.dt)
        F = np.zeros((len(t), rotor.ndof))
        F[:, 6 * (a.node - 1)] = 1.0  # step in x (= symrotor's v)
        rotor.run_time_response(a.speed, F[:50], t[:50])  # warm
        res["time_response"] = best(lambda: rotor.run_time_response(a.speed, F, t), 1)
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
