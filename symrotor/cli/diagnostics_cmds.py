"""The crack's signature: stability of the periodic rotor, orbits and order spectra."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

from symrotor.cli.common import (
    add_units,
    emit,
    in_units,
    load,
    outputs,
    parse_float,
    save_plot,
    speed_range,
    title_name,
    unit_factor,
)
from symrotor.errors import InputError

MAX_FLOQUET = 400  # speeds x depths of one stability chart (each a monodromy matrix)


def _depths(text: str | None) -> np.ndarray | None:
    import numpy as np

    if text is None:
        return None
    try:
        d = np.array([float(x) for x in text.split(",") if x.strip()])
    except ValueError:
        raise InputError("--depths", text, "expected crack depths a/D separated by commas, e.g. 0.1,0.2,0.3") from None
    if d.size == 0 or np.any(~np.isfinite(d)) or np.any(d <= 0) or np.any(d > 0.5):
        raise InputError("--depths", text, "each depth a/D must be in (0, 0.5]")
    return d


def positive_speeds(args, max_n: int) -> np.ndarray:
    """--speeds START:STOP:N [--units] for a periodic analysis (period 2 pi / W): every speed > 0, in rad/s."""
    import numpy as np

    speeds = speed_range(args, "--speeds", max_n=max_n)
    if np.any(speeds <= 0):
        raise InputError(
            "--speeds",
            args.speeds,
            "spin speeds must be > 0 (the period is 2 pi / W): the range may not reach or cross zero",
        )
    return speeds


def cmd_stability(args) -> int:
    import numpy as np

    from symrotor.timeperiodic.floquet import stability

    if args.level1:
        return _level1(args)
    rotor = load(args.rotor)
    with outputs(args, [args.rotor], ("plot",)) as out:
        if not args.speeds:
            raise InputError("--speeds", "", "required for the Floquet analysis (or --level1 at one --speed)")
        speeds = positive_speeds(args, MAX_FLOQUET)
        depths = _depths(args.depths)
        if len(speeds) * (1 if depths is None else len(depths)) > MAX_FLOQUET:
            raise InputError("--depths", args.depths, f"at most {MAX_FLOQUET} speed-depth points in one chart")
        chart = stability(rotor, speeds, depths, progress=not args.json)
        if args.plot:
            from symrotor.plots import stability_figure

            save_plot(out, "--plot", stability_figure(chart, f"{title_name(args.rotor)}: stability (Floquet)"))
        out.commit()
    if args.json:
        emit(in_units(chart.as_dict(), args))
        return 0
    if depths is None:
        for w, mu in zip(chart.speeds, chart.max_multiplier, strict=True):
            print(
                f"{w / unit_factor(args):10.2f} {args.units}  max |mu| {mu:.8f}  {'stable' if mu <= 1 + 1e-6 else 'UNSTABLE'}"
            )
    else:
        print(f"{int(np.sum(~chart.stable))} of {chart.stable.size} speed-depth points unstable")
    return 0


def _stage(text: str):
    """--stage P:DC:HC[:RATIO] (kW, mm, mm, discharge/suction density)."""
    from symrotor.analysis.level1 import Stage

    parts = text.split(":")
    if len(parts) not in (3, 4):
        raise InputError(
            "--stage", text, "expected POWER_KW:DIAMETER_MM:WIDTH_MM[:DENSITY_RATIO], e.g. 4000:350:20:1.4"
        )
    values = [parse_float(x, "--stage", positive=True) for x in parts]
    return Stage(*values)


def _level1(args) -> int:
    """`stability --level1`: the API 617 Level I screening at one speed."""
    from symrotor.analysis.level1 import level1

    rotor = load(args.rotor)
    with outputs(args, [args.rotor], ("plot",)) as out:
        if args.speeds or args.depths:
            raise InputError(
                "--speeds" if args.speeds else "--depths",
                args.speeds or args.depths,
                "goes with the Floquet analysis, not --level1 (use --speed)",
            )
        speed = None if args.speed is None else parse_float(args.speed, "--speed", positive=True) * unit_factor(args)
        stages = [_stage(t) for t in args.stage or []]
        q_max = None if args.q_max is None else parse_float(args.q_max, "--q-max", positive=True)
        res = level1(rotor, speed, args.node, stages or None, q_max)
        if args.plot:
            save_plot(out, "--plot", res.figure(f"{title_name(args.rotor)}: API 617 Level I"))
        out.commit()
    if args.json:
        emit(in_units(res.as_dict(), args))
        return 0
    q0 = "not reached" if res.q0 is None else f"{res.q0:.6g} N/m"
    print(f"Level I at {res.speed / unit_factor(args):g} {args.units}, Q at node {res.node}: Q0 {q0}")
    if res.qa is not None:
        verdict = "Level II required" if res.level2_required else "Level I passed"
        print(f"q_A {res.qa:.6g} N/m, log dec at q_A {res.log_dec_at_qa:.4g}: {verdict}")
    for reason in res.reasons:
        print(f"  {reason}")
    return 0


MAX_PERIODIC = 500  # speeds in one periodic sweep


def cmd_periodic(args) -> int:
    from symrotor.timeperiodic.steady_state import periodic

    rotor = load(args.rotor)
    with outputs(args, [args.rotor], ("plot",)) as out:
        speeds = positive_speeds(args, MAX_PERIODIC)
        if not 1 <= args.harmonics <= 8:
            raise InputError("--harmonics", str(args.harmonics), "must be in 1..8")
        node = args.node if args.node is not None else rotor.n_nodes // 2 + 1
        if not 1 <= node <= rotor.n_nodes:
            raise InputError("--node", str(node), f"node {node} does not exist (nodes 1..{rotor.n_nodes})")
        sweep = periodic(rotor, speeds, node, args.harmonics, progress=not args.json, method=args.method)
        if args.plot:
            from symrotor.plots import periodic_figure

            save_plot(out, "--plot", periodic_figure(sweep, f"{title_name(args.rotor)}: periodic steady state"))
        out.commit()
    doc = sweep.as_dict()
    if args.json:
        emit(in_units(doc, args))
        return 0
    for i, w in enumerate(sweep.speeds):
        amps = "  ".join(f"{k}X {sweep.amplitude(k)[i]:.4e}" for k in range(1, sweep.n_orders + 1))
        flag = ("" if doc["converged"][i] else "  NOT CONVERGED") + ("  UNSTABLE" if doc["stable"][i] is False else "")
        print(
            f"{w / unit_factor(args):10.2f} {args.units}  {amps}  max|mu| {doc['max_floquet_multiplier'][i]:.6f}{flag}"
        )
    return 0


def _channel(args, t, channels, data, dof: str) -> np.ndarray:
    from symrotor.io import channel_name

    key = (args.node, dof)
    if key not in channels:
        have = ", ".join(channel_name(*c) for c in channels[:8])
        raise InputError(args.response, channel_name(*key), f"no such column (the file has {have}...)")
    return data[:, channels.index(key)]


def _csv_text(args) -> str:
    from symrotor.model.reading import read_text

    return read_text(args.response, "response CSV", limit=2 * 1024**3)


def _read(args, text: str | None = None):
    """(t, channels, data) of the response CSV (its `text` when already read); its recorded
    speed and speed profile fill --speed and --speed-profile when they are not given."""
    from symrotor.io import csv_metadata, parse_response_csv

    text = _csv_text(args) if text is None else text
    _fill_recorded(args, csv_metadata(text))
    return parse_response_csv(args.response, text)


def _fill_recorded(args, meta: dict[str, str]) -> bool:
    """Set --speed-profile, else --speed, from a CSV's metadata when neither was given; False
    when one was needed and the CSV records none."""
    if getattr(args, "speed", None) is not None or getattr(args, "speed_profile", None) is not None:
        return True
    if meta.get("speed_profile", "none") != "none":
        args.speed_profile = meta["speed_profile"]
    elif "speed" in meta and float(meta["speed"]) > 0:
        args.speed = meta["speed"]
    else:
        return False
    return True


def _recorded(args) -> str:
    """The CSV's text, --speed / --speed-profile filled from its metadata before the analysis
    is chosen (InputError when neither is given nor recorded)."""
    from symrotor.io import csv_metadata

    text = _csv_text(args)
    if not _fill_recorded(args, csv_metadata(text)):
        raise InputError("--speed", "", "required: the CSV records no speed (give --speed or --speed-profile)")
    return text


def cmd_spectrum(args) -> int:
    from symrotor.signals.spectrum import orders, spectrum

    text = _recorded(args)
    if args.speed_profile is not None:
        return _tracked(args, text)
    with outputs(args, [args.response], ("plot",)) as out:
        t, channels, data = _read(args, text)
        x = _channel(args, t, channels, data, args.dof)
        speed = parse_float(args.speed, "--speed", positive=True)
        res = orders(t, x, speed, int(args.orders))
        if args.plot:
            from symrotor.plots import spectrum_figure

            f, a = spectrum(t, x)
            from symrotor.spec import DOF_UNITS

            save_plot(
                out,
                "--plot",
                spectrum_figure(
                    f, a, speed, res, f"{title_name(args.response)}: n{args.node}_{args.dof}", DOF_UNITS[args.dof]
                ),
            )
        out.commit()
    if args.json:
        emit({"node": args.node, "dof": args.dof, **res.as_dict()})
        return 0
    for k, a, p in zip(res.orders, res.amplitude, res.phase_deg, strict=True):
        print(f"{k}X  amplitude {a:.6e}  phase {p:8.2f} deg")
    print(f"over the last {res.revolutions} revolutions; residual {res.residual:.2g}")
    return 0


def _tracked(args, text: str) -> int:
    """spectrum --speed-profile: order tracking through a run-up or coast-down (of the CSV `text`)."""
    import numpy as np

    from symrotor.signals.spectrum import order_track
    from symrotor.spec import DOF_UNITS
    from symrotor.transient.speed import SpeedProfile

    if args.revolutions < 1:
        raise InputError("--revolutions", str(args.revolutions), "must be >= 1")
    with outputs(args, [args.response], ("plot",)) as out:
        t, channels, data = _read(args, text)
        x = _channel(args, t, channels, data, args.dof)
        profile = SpeedProfile.parse(args.speed_profile, float(t[-1]))
        res = order_track(t, x, profile, int(args.orders), args.revolutions, DOF_UNITS[args.dof])
        if args.plot:
            save_plot(out, "--plot", res.figure(f"{title_name(args.response)}: n{args.node}_{args.dof}"))
        out.commit()
    if args.json:
        emit({"node": args.node, "dof": args.dof, **res.as_dict()})
        return 0
    for j, k in enumerate(res.orders):
        i = int(np.argmax(res.amplitude[:, j]))
        print(f"{k}X  largest {res.amplitude[i, j]:.6e} at {res.speed[i]:.2f} rad/s")
    print(f"{len(res.speed)} windows of {res.revolutions} revolutions, {res.speed[0]:.2f} -> {res.speed[-1]:.2f} rad/s")
    return 0


def cmd_orbit(args) -> int:
    import numpy as np

    with outputs(args, [args.response], ("plot",)) as out:
        t, channels, data = _read(args)
        v, w = (_channel(args, t, channels, data, d) for d in ("v", "w"))
        marks = np.array([], dtype=int)
        if args.speed is not None:
            speed = parse_float(args.speed, "--speed", positive=True)
            period = 2 * np.pi / speed
            marks = np.unique(np.searchsorted(t, np.arange(0.0, t[-1], period)))
            marks = marks[marks < len(t)]
        if args.plot:
            from symrotor.plots import orbit_figure

            save_plot(
                out, "--plot", orbit_figure(v, w, marks, f"{title_name(args.response)}: orbit at node {args.node}")
            )
        out.commit()
    doc = {
        "node": args.node,
        "v_range": [float(v.min()), float(v.max())],
        "w_range": [float(w.min()), float(w.max())],
        "marks": int(len(marks)),
    }
    if args.json:
        emit(doc)
    else:
        print(
            f"node {args.node}: v in [{doc['v_range'][0]:.4e}, {doc['v_range'][1]:.4e}] m, "
            f"w in [{doc['w_range'][0]:.4e}, {doc['w_range'][1]:.4e}] m"
        )
    return 0


def register(sub) -> None:
    s = sub.add_parser(
        "stability",
        help="Floquet stability of the periodic rotor (rotating crack, eccentricity)",
        epilog="example: symrotor stability ROTOR.toml --speeds 100:2000:40 --plot chart.png; "
        "symrotor stability ROTOR.toml --level1 --speed 300 --stage 4000:350:20:1.4",
    )
    s.add_argument("rotor", help="rotor TOML file")
    s.add_argument("--speeds", help="START:STOP:N [--units], > 0 (the Floquet analysis)")
    add_units(s)
    s.add_argument("--depths", help="crack depths a/D of the first crack, comma-separated: a stability chart")
    s.add_argument(
        "--level1",
        action="store_true",
        help="API 617 Level I: log dec of the first forward mode against cross-coupled stiffness at --speed",
    )
    s.add_argument("--speed", help="--level1: maximum continuous speed [--units] (default: the rotor file's)")
    s.add_argument(
        "--node",
        type=int,
        help="--level1: node of the cross-coupling (default: an overhung rotor's impeller, else mid-span)",
    )
    s.add_argument("--q-max", help="--level1: largest cross-coupled stiffness [N/m] (default: 10 q_A, or to Q0)")
    s.add_argument(
        "--stage",
        action="append",
        help="--level1: a centrifugal stage POWER_KW:DIAMETER_MM:WIDTH_MM[:DENSITY_RATIO] (repeat; gives q_A)",
    )
    s.add_argument("--plot", help="PNG: largest multiplier over speed (a map over depth with --depths)")
    s.add_argument("--json", action="store_true", help="print one JSON document")
    s.set_defaults(func=cmd_stability)

    h = sub.add_parser(
        "periodic",
        help="periodic steady states under weight and unbalance (1X, 2X, 3X), with stability",
        epilog="example: symrotor periodic ROTOR.toml --speeds 200:400:41 --harmonics 3 --node 4 --plot p.png",
    )
    h.add_argument("rotor", help="rotor TOML file (gravity, unbalance, breathing or turning cracks)")
    h.add_argument("--speeds", required=True, help="START:STOP:N [--units], > 0")
    add_units(h)
    h.add_argument("--harmonics", type=int, default=3, help="orders reported, 1..8 (default 3)")
    h.add_argument("--node", type=int, help="node reported (default: mid-span)")
    h.add_argument(
        "--method",
        choices=["hb", "shooting"],
        default="hb",
        help="harmonic balance (AFT, CasADi Jacobian, continuation over speed) or shooting over one period",
    )
    h.add_argument("--plot", help="PNG: order amplitudes over speed, unstable speeds shaded")
    h.add_argument("--json", action="store_true", help="print one JSON document")
    h.set_defaults(func=cmd_periodic)

    p = sub.add_parser(
        "spectrum",
        help="1X, 2X, 3X amplitude and phase of a response, and its spectrum",
        epilog="example: symrotor spectrum r.csv --node 13 --dof v --speed 1000 --plot s.png",
    )
    p.add_argument("response", help="response CSV (symrotor response --out)")
    p.add_argument("--node", type=int, required=True, help="node")
    p.add_argument("--dof", default="v", choices=["v", "w", "beta", "gamma", "phi"], help="DOF (default v)")
    speed = p.add_mutually_exclusive_group()
    speed.add_argument("--speed", help="spin speed [rad/s] of the record (default: the one the CSV records)")
    speed.add_argument(
        "--speed-profile",
        help="W0:W1 [rad/s]: a run-up or coast-down record (response "
        "--speed-profile; default: the CSV's): orders tracked window by window, and a waterfall plot",
    )
    p.add_argument("--revolutions", type=int, default=4, help="revolutions per tracking window (--speed-profile)")
    p.add_argument("--orders", default="3", choices=[str(k) for k in range(1, 9)], help="orders fitted (default 3)")
    p.add_argument("--plot", help="PNG of the spectrum against order (--speed-profile: order tracking and waterfall)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=cmd_spectrum)

    o = sub.add_parser(
        "orbit",
        help="the orbit (w against v) of a node, with once-per-revolution marks",
        epilog="example: symrotor orbit r.csv --node 13 --speed 1000 --plot orbit.png",
    )
    o.add_argument("response", help="response CSV (symrotor response --out)")
    o.add_argument("--node", type=int, required=True, help="node")
    o.add_argument("--speed", help="spin speed [rad/s]: marks once per revolution")
    o.add_argument("--plot", help="PNG of the orbit")
    o.add_argument("--json", action="store_true", help="print one JSON document")
    o.set_defaults(func=cmd_orbit)
