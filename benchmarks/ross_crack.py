"""ROSS's run_crack on a symrotor rotor file: the steady 0X, 1X and 2X response of a breathing
crack under unbalance and gravity at several speeds, and the time of a run-up (the stored
reference of tests/test_ross_crack.py and the run-up ratio of `symrotor bench`).

Run with an interpreter that has ross-rotordynamics 3.1.0 (it needs no symrotor):
    $ROSS_PYTHON benchmarks/ross_crack.py tests/data/crack_jeffcott.toml --element 7 --depth 0.3 \
        --node 9 --speeds 100:140:9,180 --out tests/data/ross_crack_jeffcott.json
ROSS has 6 DOF per node (x, y, z, alpha, beta, theta); symrotor's (v, w) are ROSS's (x, y), and
ROSS's weight acts along -y, symrotor's gravity = [0, -9.8065]. ROSS integrates with Newmark
(average acceleration) and the crack force (K_elem - K_crack(Omega t)) x of the previous step.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ross_reference import parts  # noqa: E402

G = 9.8065  # ROSS's default gravity [m/s^2]


def harmonics(t: np.ndarray, x: np.ndarray, speed: float, periods: int) -> dict[int, complex]:
    """0X, 1X, 2X, 3X of x(t) over its last `periods` whole revolutions: x = sum Re(X_k e^{i k W t})."""
    T = 2 * np.pi / speed
    keep = t >= t[-1] - periods * T
    tt, xx = t[keep], x[keep]
    tt, xx = tt[: len(tt) - 1], xx[: len(xx) - 1]  # a whole number of periods, one end
    out = {}
    for k in range(4):
        e = np.exp(-1j * k * speed * tt)
        out[k] = complex((2 if k else 1) * np.mean(xx * e))
    return out


def static_sag(rotor, node: int, element: int | None = None, depth: float = 0.0) -> float:
    """Deflection along y [m] at `node` (0-based) under ROSS's weight, uncracked or with the
    crack of `element` held open (Mayes at angle pi: its weak direction along y)."""
    from ross.faults.crack import Crack

    K = rotor.K(0)
    if element is not None:
        c = Crack(rotor, element, depth, "Mayes")
        K[np.ix_(c.dofs, c.dofs)] += c.mayes(np.pi) - c.K_elem
    held = {6 * i + k for i in range(len(rotor.nodes)) for k in (2, 5)}  # axial and torsion: no load, no stiffness
    free = [i for i in range(rotor.ndof) if i not in held]
    x = np.linalg.solve(K[np.ix_(free, free)], rotor.gravitational_force()[free])
    return float(x[free.index(6 * node + 1)])


def main() -> int:
    import ross as rs

    a = argparse.ArgumentParser()
    a.add_argument("rotor")
    a.add_argument("--element", type=int, required=True, help="ROSS shaft element (0-based) holding the crack")
    a.add_argument("--depth", type=float, required=True, help="a/D")
    a.add_argument("--node", type=int, required=True, help="probe node, symrotor numbering (1-based)")
    a.add_argument("--speeds", default="", help="A:B:N and/or single values, comma separated [rad/s]")
    a.add_argument("--t-end", type=float, default=1.5)
    a.add_argument("--dt", type=float, default=1e-4)
    a.add_argument("--periods", type=int, default=8, help="revolutions analysed at the end of each run")
    a.add_argument("--runup", default="50:250:1.0", help="W0:W1:T of the timed run-up")
    a.add_argument("--static-depths", default="0.166,0.3", help="depths whose open-crack sag is recorded")
    a.add_argument("--out", required=True)
    args = a.parse_args()

    import tomllib

    d = tomllib.loads(Path(args.rotor).read_text())
    rotor = rs.Rotor(*parts(args.rotor))
    speeds = []
    for part in filter(None, args.speeds.split(",")):
        if ":" in part:
            lo, hi, n = part.split(":")
            speeds += list(np.linspace(float(lo), float(hi), int(n)))
        else:
            speeds.append(float(part))
    unb = [(x["node"] - 1, x.get("unbalance", 0.0), np.deg2rad(x.get("phase", 0.0))) for x in d.get("disk", [])]
    unb = [u for u in unb if u[1] > 0]
    nodes, mags, phases = [u[0] for u in unb], [u[1] for u in unb], [u[2] for u in unb]
    probe = 6 * (args.node - 1)
    rows = []
    for w in speeds:
        t = np.arange(0.0, args.t_end + args.dt / 2, args.dt)
        t0 = time.perf_counter()
        res = rotor.run_crack(args.element, args.depth, nodes, mags, phases, w, t, crack_model="Mayes")
        cpu = time.perf_counter() - t0
        yout = np.asarray(res.yout)
        row = {"speed": w, "cpu": cpu}
        for name, off in (("x", 0), ("y", 1)):
            h = harmonics(np.asarray(res.t), yout[:, probe + off], w, args.periods)
            row[name] = {str(k): [abs(v), float(np.angle(v))] for k, v in h.items()}
        rows.append(row)
        print(
            f"{w:8.2f} rad/s  2X x {row['x']['2'][0]:.3e}  1X x {row['x']['1'][0]:.3e}  ({cpu:.1f} s)", file=sys.stderr
        )
    w0, w1, T = map(float, args.runup.split(":"))
    t = np.arange(0.0, T + args.dt / 2, args.dt)
    ramp = w0 + (w1 - w0) * t / T
    rotor.run_crack(args.element, args.depth, nodes, mags, phases, ramp[:200], t[:200], crack_model="Mayes")  # warm
    t0 = time.perf_counter()
    coarse = rotor.run_crack(args.element, args.depth, nodes, mags, phases, ramp, t, crack_model="Mayes")
    runup = time.perf_counter() - t0
    t2 = np.arange(0.0, T + args.dt / 4, args.dt / 2)  # the same run at half the step: its own change
    fine = rotor.run_crack(
        args.element, args.depth, nodes, mags, phases, w0 + (w1 - w0) * t2 / T, t2, crack_model="Mayes"
    )
    yc, yf = np.asarray(coarse.yout)[:, probe + 1], np.asarray(fine.yout)[::2, probe + 1]
    change = float(np.linalg.norm(yc - yf) / np.linalg.norm(yf))
    motion = float(np.linalg.norm(yc - yf) / np.linalg.norm(yf - yf[0]))  # the motion about the sag
    probe_node = args.node - 1
    static = {"uncracked": static_sag(rotor, probe_node)}
    static["open_crack"] = {
        f"{float(x):g}": static_sag(rotor, probe_node, args.element, float(x)) for x in args.static_depths.split(",")
    }
    doc = {
        "ross_version": rs.__version__,
        "static_sag_y": static,
        "rotor": Path(args.rotor).name,
        "crack": {"element": args.element, "depth": args.depth, "model": "Mayes"},
        "gravity": [0.0, -G],
        "probe_node": args.node,
        "t_end": args.t_end,
        "dt": args.dt,
        "periods": args.periods,
        "rows": rows,
        "runup": {
            "w0": w0,
            "w1": w1,
            "t_end": T,
            "dt": args.dt,
            "cpu": runup,
            "change_at_half_step": change,
            "motion_change_at_half_step": motion,
        },
    }
    Path(args.out).write_text(json.dumps(doc, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
