"""The `symrotor` command line (SPEC §4). Every command has --help; --json prints one document.

Bad input is reported as one line `symrotor: error: FILE: key: problem` with exit status 2
(a traceback only with --debug).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from symrotor.model.errors import InputError


def _emit(obj: dict) -> None:
    def default(o):
        if isinstance(o, np.generic):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
        raise TypeError(type(o))

    text = json.dumps(obj, indent=2, default=default, allow_nan=False)
    sys.stdout.write(text + "\n")


def parse_range(text: str, option: str, integer_count: bool = True) -> np.ndarray:
    """START:STOP:N -> N evenly spaced values."""
    parts = text.split(":")
    if len(parts) != 3:
        raise InputError(option, text, "expected START:STOP:N")
    try:
        start, stop = float(parts[0]), float(parts[1])
        n = int(parts[2])
    except ValueError:
        raise InputError(option, text, "START and STOP must be numbers and N an integer") from None
    if not (np.isfinite(start) and np.isfinite(stop)):
        raise InputError(option, text, "START and STOP must be finite")
    if n < 1:
        raise InputError(option, text, "N must be >= 1")
    return np.linspace(start, stop, n)


def parse_float(text: str, option: str, positive: bool = False) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(option, text, "expected a number") from None
    if not np.isfinite(v):
        raise InputError(option, text, "must be finite")
    if positive and v <= 0:
        raise InputError(option, text, "must be > 0")
    return v


def parse_point_force(text: str, option: str, rotor) -> tuple[int, str, float]:
    """NODE:DOF:AMP for static loads."""
    from symrotor.model import DOF_NAMES

    parts = text.split(":")
    if len(parts) != 3:
        raise InputError(option, text, "expected NODE:DOF:AMP, e.g. 4:v:1000")
    node_s, dof, amp_s = parts
    try:
        node = int(node_s)
    except ValueError:
        raise InputError(option, text, f"node {node_s!r} is not an integer") from None
    if not 1 <= node <= rotor.n_nodes:
        raise InputError(option, text, f"node {node} does not exist (nodes 1..{rotor.n_nodes})")
    if dof not in DOF_NAMES:
        raise InputError(option, text, f"unknown DOF {dof!r} (valid: {', '.join(DOF_NAMES)})")
    return node, dof, parse_float(amp_s, option)


# ---- commands ----------------------------------------------------------------------------


def cmd_generate(args) -> int:
    from symrotor.generate.writer import check, write
    from symrotor.paths import generated_dir

    out = Path(args.out) if args.out else generated_dir()
    if args.check:
        stale = check(out)
        if args.json:
            _emit({"directory": str(out), "stale": stale, "up_to_date": not stale})
        elif stale:
            print(f"symrotor: {out} is stale: {', '.join(stale)} differ from a fresh generation; "
                  "run `symrotor generate`", file=sys.stderr)  # fmt: skip
        else:
            print(f"{out}: up to date")
        return 1 if stale else 0
    t0 = time.perf_counter()
    files = write(out)
    if args.json:
        _emit({"directory": str(out), "files": files, "seconds": time.perf_counter() - t0})
    else:
        print(f"wrote {', '.join(files)} to {out} in {time.perf_counter() - t0:.1f} s")
    return 0


def cmd_verify(args) -> int:
    from symrotor.verify import run_checks

    checks = run_checks()
    ok = all(c.passed for c in checks)
    if args.json:
        _emit({"checks": [c.as_json() for c in checks], "pass": ok})
    else:
        for c in checks:
            flag = "PASS" if c.passed else "FAIL"
            print(f"{flag}  {c.name}: {c.value:.6g} (reference {c.reference:.6g}, tol {c.tolerance:g})")
        print(f"{sum(c.passed for c in checks)}/{len(checks)} checks passed")
    return 0 if ok else 1


def _load(path: str):
    from symrotor.model import load_rotor

    return load_rotor(path)


def cmd_modal(args) -> int:
    from symrotor.analysis.modal import modal

    rotor = _load(args.rotor)
    speed = rotor.speed if args.speed is None else parse_float(args.speed, "--speed")
    res = modal(rotor, speed, args.modes)
    if args.plot:
        from symrotor.assemble import assemble_system
        from symrotor.output import save_figure
        from symrotor.plots import mode_shapes_figure

        nodes = assemble_system(rotor).disc.nodes
        save_figure(mode_shapes_figure(nodes, res.modes, n=min(args.modes or 6, 8),
                                       title=f"{Path(args.rotor).name} at {speed:g} rad/s"), args.plot)  # fmt: skip
    if args.json:
        _emit(res.as_json())
    else:
        print(f"speed {speed:g} rad/s; {res.rigid_body_modes} rigid-body eigenvalues left out")
        print(f"{'mode':>4} {'freq [rad/s]':>14} {'freq [Hz]':>11} {'zeta':>10} {'log dec':>10}  whirl")
        for i, m in enumerate(res.modes, 1):
            print(f"{i:4d} {m.frequency:14.4f} {m.frequency / 2 / np.pi:11.4f} {m.damping_ratio:10.5f} {m.log_dec:10.5f}  {m.whirl}")
    return 0


def cmd_campbell(args) -> int:
    from symrotor.analysis.campbell import campbell

    rotor = _load(args.rotor)
    speeds = parse_range(args.speeds, "--speeds")
    res = campbell(rotor, speeds, n_modes=args.modes, progress=not args.json)
    if args.plot:
        from symrotor.output import save_figure
        from symrotor.plots import campbell_figure

        save_figure(campbell_figure(res, f"Campbell diagram: {Path(args.rotor).name}"), args.plot)
    if args.json:
        _emit(res.as_json())
    else:
        for j in range(res.frequencies.shape[1]):
            print(f"mode {j + 1}: {res.frequencies[0, j]:.2f} -> {res.frequencies[-1, j]:.2f} rad/s")
        for c in res.critical:
            print(f"critical speed {c['speed']:.2f} rad/s (mode {c['mode']}, {c['whirl']})")
    return 0


def cmd_static(args) -> int:
    from symrotor.analysis.static import static

    rotor = _load(args.rotor)
    forces = [parse_point_force(f, "--force", rotor) for f in args.force]
    res = static(rotor, forces)
    if args.json:
        _emit(res.as_json())
    else:
        print(f"{'node':>4} {'v [m]':>13} {'w [m]':>13} {'beta':>13} {'gamma':>13} {'phi':>13}")
        for i, row in enumerate(res.displacement, 1):
            print(f"{i:4d} " + " ".join(f"{x:13.5e}" for x in row))
    return 0


def write_csv(path: str, t: np.ndarray, columns: list[str], table: np.ndarray) -> None:
    """CSV with columns t, then `columns` (written atomically)."""
    from symrotor.output import atomic_path

    with atomic_path(path, "--out") as tmp:
        with open(tmp, "w") as f:
            f.write(",".join(["t", *columns]) + "\n")
            np.savetxt(f, np.column_stack([t, table]), delimiter=",", fmt="%.10e")


def cmd_response(args) -> int:
    from symrotor.response import parse_load, response

    rotor = _load(args.rotor)
    loads = [parse_load(f, rotor) for f in args.force]
    t_end = parse_float(args.t_end, "--t-end", positive=True)
    dt = parse_float(args.dt, "--dt", positive=True)
    if args.out:
        from symrotor.output import _check_target

        _check_target(Path(args.out), "--out")
    res = response(rotor, loads, t_end, dt, args.method, args.modes, correction=args.static_correction)
    if args.out:
        write_csv(args.out, res.t, res.columns(), res.displacement.reshape(len(res.t), -1))
    if args.plot:
        from symrotor.output import save_figure
        from symrotor.plots import response_figure

        ld = loads[0]
        series = {f"n{ld.node}_v": res.series(ld.node, "v"), f"n{ld.node}_w": res.series(ld.node, "w")}
        save_figure(response_figure(res.t, series, f"{Path(args.rotor).name}: {', '.join(x.label() for x in loads)} ({args.method})",
                                    "displacement [m]"), args.plot)  # fmt: skip
    if args.json:
        s = res.summary()
        s["loads"] = [x.label() for x in loads]
        _emit(s)
    else:
        print(f"{args.method} model{'' if res.modes_kept is None else f', {res.modes_kept} modal coordinates'}; "
              f"{len(res.t)} samples; CPU {res.cpu_time:.3f} s" + (f"; wrote {args.out}" if args.out else ""))  # fmt: skip
    return 0


def cmd_reproduce(args) -> int:
    from symrotor.output import _check_target
    from symrotor.reproduce import reproduce

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError("--out", str(out), "exists and is not a folder")
    if out.exists():
        _check_target(out / "report.md", "--out")
    rows = reproduce(out, progress=not args.json)
    if args.json:
        _emit({"out": str(out), "figures": rows})
    else:
        print(f"wrote {len(rows)} figures and report.md to {out}")
    return 0


def cmd_bench(args) -> int:
    import importlib.util

    from symrotor.paths import PROJECT_ROOT

    path = PROJECT_ROOT / "benchmarks" / "suite.py"
    if not path.exists():
        raise InputError("bench", str(path), "the benchmark suite is not installed (a source checkout has it)")
    spec = importlib.util.spec_from_file_location("symrotor_bench_suite", path)
    suite = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(suite)
    res = suite.run(quick=args.quick, progress=not args.json)
    if args.json:
        _emit(res)
    else:
        print(f"{'benchmark':<72} {'value':>12} {'unit':<4} {'ratio':>8}  baseline")
        for r in res["results"]:
            ratio = "" if r["ratio"] is None else f"{r['ratio']:.2f}"
            print(f"{r['name'][:72]:<72} {r['value']:12.4g} {r['unit']:<4} {ratio:>8}  {r['baseline'] or ''}")
    return 0


def cmd_sensitivity(args) -> int:
    rotor = _load(args.rotor)
    if not rotor.crack:
        raise InputError(args.rotor, "crack", "sensitivities are taken at a crack: add a [[crack]]")
    speed = rotor.speed if args.speed is None else parse_float(args.speed, "--speed")
    if args.force:
        return _response_sensitivity(args, rotor, speed)
    for opt in ("t_end", "dt", "out", "plot"):
        if getattr(args, opt):
            raise InputError(f"--{opt.replace('_', '-')}", str(getattr(args, opt)), "goes with --force (time-response sensitivities)")
    if args.shapes:
        from symrotor.detect.shape_sensitivity import shape_sensitivity

        sh = shape_sensitivity(rotor, speed, args.modes)
        if args.json:
            _emit(sh.as_json())
            return 0
    from symrotor.detect.sensitivity import sensitivity

    res = sensitivity(rotor, speed, args.modes)
    if args.json:
        _emit(res.as_json())
        return 0
    print(f"{'freq [rad/s]':>13} {'whirl':>9} {'d/dx [1/s/m]':>14} {'d/ddepth [1/s]':>15} {'d/dangle [1/s/deg]':>19}"
          + (f" {'|d shape/dx|':>13} {'|d shape/ddepth|':>17}" if args.shapes else ""))  # fmt: skip
    for k, (f, w, d) in enumerate(zip(res.frequencies, res.whirl, res.derivative, strict=True)):
        tail = ""
        if args.shapes:
            nd = np.linalg.norm(sh.derivative[k], axis=0)
            tail = f" {nd[0]:13.4g} {nd[1]:17.4g}"
        print(f"{f:13.3f} {w:>9} {d[0]:14.5g} {d[1]:15.5g} {d[2]:19.5g}{tail}")
    return 0


def _response_sensitivity(args, rotor, speed: float) -> int:
    from symrotor.detect.response_sensitivity import response_sensitivity
    from symrotor.response import parse_load
    from symrotor.response.crack_models import is_time_varying
    from symrotor.response.solve import sample_times

    loads = [parse_load(f, rotor) for f in args.force]
    if args.t_end is None or args.dt is None:
        raise InputError("--t-end" if args.t_end is None else "--dt", "", "needed with --force")
    t = sample_times(parse_float(args.t_end, "--t-end", positive=True), parse_float(args.dt, "--dt", positive=True))
    if is_time_varying(rotor):
        raise InputError(args.rotor, "crack", "time-response sensitivities need the time-invariant model "
                         "(an open crack in the inertial frame, no eccentricity)")  # fmt: skip
    for opt in ("out", "plot"):
        if getattr(args, opt):
            from symrotor.output import _check_target

            _check_target(Path(getattr(args, opt)), f"--{opt}")
    res = response_sensitivity(rotor, loads, t, speed)
    if args.out:
        write_csv(args.out, res.t, res.columns(), res.table())
    ld = loads[0]
    y, dy = res.series(ld.node, ld.dof)
    if args.plot:
        from symrotor.output import save_figure
        from symrotor.plots import sensitivity_figure

        save_figure(sensitivity_figure(res.t, y, dy, f"n{ld.node}_{ld.dof}"), args.plot)
    peaks = {p: float(np.abs(dy[:, j]).max()) for j, p in enumerate(("x", "depth", "angle"))}
    if args.json:
        _emit({"loads": [x.label() for x in loads], "speed": speed, "n_samples": len(t), "channel": f"n{ld.node}_{ld.dof}",
               "peak": float(np.abs(y).max()), "peak_derivative": peaks, "out": args.out})  # fmt: skip
    else:
        print(f"n{ld.node}_{ld.dof}: peak {np.abs(y).max():.4g}; peak derivative per m {peaks['x']:.4g}, "
              f"per unit a/D {peaks['depth']:.4g}, per deg {peaks['angle']:.4g}" + (f"; wrote {args.out}" if args.out else ""))  # fmt: skip
    return 0


def cmd_identify(args) -> int:
    from symrotor.detect.identify import identify
    from symrotor.detect.measured import load_measured
    from symrotor.response import parse_load

    rotor = _load(args.rotor)
    loads = [parse_load(f, rotor) for f in args.force or []]
    noise = parse_float(args.noise, "--noise", positive=True)
    if args.starts < 1:
        raise InputError("--starts", str(args.starts), "must be >= 1")
    if args.plot:
        from symrotor.output import _check_target

        _check_target(Path(args.plot), "--plot")
    meas = load_measured(args.measured, rotor, loads)
    res = identify(rotor, meas, noise=noise, n_starts=args.starts)
    if args.plot:
        from symrotor.output import save_figure
        from symrotor.plots import identification_figure

        save_figure(identification_figure(rotor, meas, res), args.plot)
    if args.json:
        _emit(res.as_json())
    elif res.crack is None:
        print(f"no significant crack: the uncracked model matches to {res.uncracked_residual:.2e} (rms, relative)")
    else:
        c, u = res.crack, res.uncertainty
        angle = "angle not observable" if c["angle"] is None else f"angle {c['angle']:.2f} +- {u['angle']:.2f} deg"
        print(f"crack at x = {c['x']:.4f} +- {u['x']:.4f} m, depth a/D = {c['depth']:.4f} +- {u['depth']:.4f}, {angle}; "
              f"residual {res.residual:.2e} (uncracked {res.uncracked_residual:.2e}); identifiable: {res.identifiable}")  # fmt: skip
    return 0


def cmd_sweep(args) -> int:
    try:
        import distributed  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError:
        raise InputError("sweep", "", "needs dask[distributed] and pyarrow: pip install -e '.[sweep]'") from None
    from symrotor.detect.sweep import contour_figure, sweep, write_parquet
    from symrotor.output import _check_target

    rotor = _load(args.rotor)
    xs = parse_range(args.crack_x, "--crack-x")
    ds = parse_range(args.depth, "--depth")
    if np.any(xs <= 0) or np.any(xs >= rotor.length):
        raise InputError("--crack-x", args.crack_x, f"positions must lie inside the shaft (0, {rotor.length:g}) m")
    if np.any(ds <= 0) or np.any(ds >= 1):
        raise InputError("--depth", args.depth, "depths a/D must lie in (0, 1)")
    if not str(args.out).endswith(".parquet"):
        raise InputError("--out", args.out, "expected a .parquet file")
    _check_target(Path(args.out), "--out")
    speed = rotor.speed if args.speed is None else parse_float(args.speed, "--speed")
    load = None
    if args.force:
        from symrotor.assemble import assemble_system, dof_index
        from symrotor.response import parse_load

        load = parse_load(args.force, rotor)
        if load.kind == "impulse":
            raise InputError("--force", args.force, "a sweep's response feature needs a step (static) or harmonic load")
        if dof_index(load.node, load.dof) not in set(assemble_system(rotor.with_cracks(())).free.tolist()):
            raise InputError("--force", args.force, f"node {load.node} {load.dof} is held by a support")
    res = sweep(rotor, xs, ds, speed, args.modes or 6, args.scheduler, args.workers, progress=not args.json, load=load)
    write_parquet(res, args.out)
    if args.plot:
        from symrotor.output import save_figure

        save_figure(contour_figure(res), args.plot)
    summary = {"out": args.out, "scenarios": len(res.x), "seconds": res.seconds, "compute_seconds": res.compute_seconds,
               "workers": res.workers, "scenarios_per_second": res.throughput, "baseline": res.baseline.tolist()}  # fmt: skip
    if res.feature is not None:
        summary["feature"] = {"column": res.feature_name, "uncracked": res.feature_baseline}
    if args.json:
        _emit(summary)
    else:
        print(f"{len(res.x)} scenarios on {res.workers} workers in {res.seconds:.1f} s ({res.throughput:.1f} per second "
              f"once the workers were up); wrote {args.out}")  # fmt: skip
    return 0


def build_parser() -> argparse.ArgumentParser:
    from symrotor import __version__

    p = argparse.ArgumentParser(prog="symrotor", description="Dynamics of rotor-bearing systems with cracked shafts.")
    p.add_argument("--version", action="version", version=f"symrotor {__version__}")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="rederive the element and regenerate generated/")
    g.add_argument("--check", action="store_true", help="exit 1 when generated/ differs from a fresh generation")
    g.add_argument("--out", help="output folder (default: the project's generated/)")
    g.add_argument("--json", action="store_true")
    g.set_defaults(func=cmd_generate)

    v = sub.add_parser("verify", help="check the derivation against the paper and closed forms")
    v.add_argument("--json", action="store_true")
    v.set_defaults(func=cmd_verify)

    m = sub.add_parser("modal", help="damped modes at a speed")
    m.add_argument("rotor")
    m.add_argument("--speed", help="spin speed [rad/s] (default: the file's speed)")
    m.add_argument("--modes", type=int, default=None, help="number of modes to report")
    m.add_argument("--plot", help="write mode shapes to this PNG")
    m.add_argument("--json", action="store_true")
    m.set_defaults(func=cmd_modal)

    c = sub.add_parser("campbell", help="Campbell diagram over a speed range")
    c.add_argument("rotor")
    c.add_argument("--speeds", required=True, help="START:STOP:N [rad/s]")
    c.add_argument("--modes", type=int, default=6)
    c.add_argument("--plot", help="write the diagram to this PNG")
    c.add_argument("--json", action="store_true")
    c.set_defaults(func=cmd_campbell)

    s = sub.add_parser("static", help="static deflection under point loads")
    s.add_argument("rotor")
    s.add_argument("--force", action="append", required=True, help="NODE:DOF:AMP (repeatable)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_static)

    r = sub.add_parser("response", help="time response to step, impulse and harmonic loads")
    r.add_argument("rotor")
    r.add_argument("--force", action="append", required=True,
                   help="step|impulse|harmonic:NODE:DOF:AMP[:FREQ] (repeatable; FREQ in rad/s)")
    r.add_argument("--t-end", required=True, help="end time [s]")
    r.add_argument("--dt", required=True, help="sampling step [s]")
    r.add_argument("--method", choices=["full", "reduced"], default="full")
    r.add_argument("--modes", type=int, default=None, help="complex modal coordinates kept (reduced)")
    r.add_argument("--static-correction", action="store_true", help="add the truncated modes' static part")
    r.add_argument("--out", help="CSV: t, then n{node}_{dof}")
    r.add_argument("--plot", help="PNG of the loaded node's v and w")
    r.add_argument("--json", action="store_true")
    r.set_defaults(func=cmd_response)

    rp = sub.add_parser("reproduce", help="the paper's Figs 1-11 and report.md")
    rp.add_argument("--out", default="out", help="output folder (created)")
    rp.add_argument("--json", action="store_true")
    rp.set_defaults(func=cmd_reproduce)

    b = sub.add_parser("bench", help="benchmarks (ratios against baselines measured in the same run)")
    b.add_argument("--quick", action="store_true", help="smaller sizes, fewer repetitions")
    b.add_argument("--json", action="store_true")
    b.set_defaults(func=cmd_bench)

    se = sub.add_parser("sensitivity", help="d(frequency, mode shape or time response)/d(crack x, depth, angle), exact")
    se.add_argument("rotor")
    se.add_argument("--speed")
    se.add_argument("--modes", type=int, default=None)
    se.add_argument("--shapes", action="store_true", help="also the mode shapes' derivatives")
    se.add_argument("--force", action="append", help="time-response sensitivities to these loads (as for response)")
    se.add_argument("--t-end", help="end time [s] (with --force)")
    se.add_argument("--dt", help="sampling step [s] (with --force)")
    se.add_argument("--out", help="CSV: t, then d{x,depth,angle}_n{node}_{dof} (with --force)")
    se.add_argument("--plot", help="PNG of the first load's DOF and its derivatives (with --force)")
    se.add_argument("--json", action="store_true")
    se.set_defaults(func=cmd_sensitivity)

    ide = sub.add_parser("identify", help="estimate a crack from measured frequencies or a measured response (IPOPT)")
    ide.add_argument("rotor", help="the uncracked rotor")
    ide.add_argument("--measured", required=True,
                     help='frequencies: JSON/TOML {"frequencies": [{"speed": W, "values": [...]}]}; or a response CSV')
    ide.add_argument("--force", action="append", help="the loads that produced a measured response (as for response)")
    ide.add_argument("--noise", default="1e-4",
                     help="relative uncertainty of a measured frequency, or of a response sample against its RMS")
    ide.add_argument("--plot", help="PNG: measurement against the identified and the uncracked model")
    ide.add_argument("--starts", type=int, default=4, help="IPOPT starts spread along the shaft")
    ide.add_argument("--json", action="store_true")
    ide.set_defaults(func=cmd_identify)

    sw = sub.add_parser("sweep", help="frequencies over a grid of crack positions and depths (Dask)")
    sw.add_argument("rotor", help="the uncracked rotor")
    sw.add_argument("--crack-x", required=True, help="START:STOP:N [m]")
    sw.add_argument("--depth", required=True, help="START:STOP:N (a/D)")
    sw.add_argument("--speed")
    sw.add_argument("--modes", type=int, default=None, help="frequencies per scenario (default 6)")
    sw.add_argument("--scheduler", help="address of a running distributed scheduler (default: a local cluster)")
    sw.add_argument("--force", help="step|harmonic:NODE:DOF:AMP[:FREQ]: also the static deflection or the "
                    "steady-state amplitude at that DOF (column static_n{node}_{dof} or amp_n{node}_{dof})")
    sw.add_argument("--workers", type=int, default=2, help="local cluster size")
    sw.add_argument("--out", required=True, help="FILE.parquet")
    sw.add_argument("--plot", help="contour PNG of the first frequency's change")
    sw.add_argument("--json", action="store_true")
    sw.set_defaults(func=cmd_sweep)

    return p




def main(argv: list[str] | None = None) -> int:
    import warnings

    from symrotor.analysis.static import FreeMotionError
    from symrotor.kernels import KernelError

    def one_line(message, category, filename, lineno, file=None, line=None):
        print(f"symrotor: warning: {message}", file=sys.stderr)

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if getattr(args, "modes", None) is not None and args.modes < 1:
            raise InputError("--modes", str(args.modes), "must be >= 1")
        with warnings.catch_warnings():
            warnings.simplefilter("default", UserWarning)
            warnings.showwarning = one_line
            return int(args.func(args) or 0)
    except InputError as exc:
        if args.debug:
            raise
        print(f"symrotor: error: {exc}", file=sys.stderr)
        return 2
    except FreeMotionError as exc:
        if args.debug:
            raise
        print(f"symrotor: error: {getattr(args, 'rotor', '')}: {exc}", file=sys.stderr)
        return 2
    except KernelError as exc:
        if args.debug:
            raise
        print(f"symrotor: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
