"""Frequency-domain commands: unbalance, frf, critical."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    pass

from symrotor.cli.common import (
    UNIT_FACTORS,
    add_crack_state,
    add_units,
    emit,
    in_units,
    load,
    outputs,
    parse_dof_ref,
    parse_float,
    save_plot,
    speed_of,
    speed_range,
    title_name,
    unit_factor,
)
from symrotor.errors import InputError


def _nodes(text: str | None, rotor) -> list[int] | None:
    if text is None:
        return None
    try:
        nodes = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError("--nodes", text, "expected node numbers separated by commas, e.g. 1,13") from None
    for n in nodes:
        if not 1 <= n <= rotor.n_nodes:
            raise InputError("--nodes", text, f"node {n} does not exist (nodes 1..{rotor.n_nodes})")
    return nodes or None


def _unbalance(text: str, rotor) -> tuple[int, float, float]:
    """NODE:MAG:PHASE -> (node, magnitude [kg m], phase [deg]), checked (symrotor.checks)."""
    from symrotor.checks import unbalances_of

    parts = str(text).split(":")
    if len(parts) != 3:
        raise InputError("--unbalance", text, "expected NODE:MAG:PHASE (kg m, deg), e.g. 5:1e-4:90")
    try:
        node, mag, phase = int(parts[0]), float(parts[1]), float(parts[2])
    except ValueError:
        raise InputError("--unbalance", text, "NODE must be an integer, MAG and PHASE numbers") from None
    return unbalances_of(rotor, [(node, mag, phase)], "--unbalance")[0]


def cmd_unbalance(args) -> int:
    from symrotor.analysis.harmonic import unbalance_response

    rotor = load(args.rotor)
    with outputs(args, [args.rotor], ("plot", "polar")) as out:
        speeds = speed_range(args, "--speeds")
        extra = [_unbalance(text, rotor) for text in args.unbalance or []]
        res = unbalance_response(
            rotor, speeds, _nodes(args.nodes, rotor), crack_state=args.crack_state, unbalance=extra
        )
        title = f"Unbalance response: {title_name(args.rotor)}"
        if args.plot:
            save_plot(out, "--plot", res.figure("bode", title, unit=args.units))
        if args.polar:
            save_plot(out, "--polar", res.figure("polar", title))
        out.commit()
    if args.json:
        emit(in_units(res.as_dict(), args))
        return 0
    f = unit_factor(args)
    if not res.peaks:  # a range below the first critical speed, or a rotor free in space
        big = res.largest
        print(
            f"no resonance peak between {res.speeds[0] / f:g} and {res.speeds[-1] / f:g} {args.units}; the largest "
            f"amplitude is {big.amplitude:.4e} m ({big.dof} at node {big.node}, {big.speed / f:g} {args.units})"
        )
        return 0
    print(f"{'node':>4} {'dof':>3} {f'peak speed [{args.units}]':>19} {'amplitude [m]':>14} {'AF':>7} {'SM [%]':>8}")
    for p in res.peaks:
        af = "-" if p.amplification_factor is None else f"{p.amplification_factor:.2f}"
        sm = "-" if p.separation_margin is None else f"{p.separation_margin:.1f}"
        print(f"{p.node:4d} {p.dof:>3} {p.speed / f:19.2f} {p.amplitude:14.4e} {af:>7} {sm:>8}")
    return 0


def cmd_frf(args) -> int:
    import numpy as np

    from symrotor.analysis.harmonic import frf

    rotor = load(args.rotor)
    with outputs(args, [args.rotor], ("plot",)) as out:
        inp = parse_dof_ref(args.input, "--input", rotor)
        outp = parse_dof_ref(args.output, "--output", rotor)
        freqs = speed_range(args, "--freqs")
        tol = parse_float(args.tol, "--tol", positive=True)
        res = frf(rotor, inp, outp, freqs, speed_of(args, rotor), args.method, tol, crack_state=args.crack_state)
        if args.plot:
            save_plot(
                out,
                "--plot",
                res.figure(f"FRF {args.input} -> {args.output}: {title_name(args.rotor)}", unit=args.units),
            )
        out.commit()
    if args.json:
        emit(in_units(res.as_dict(), args))
        return 0
    k, u, f = int(np.argmax(np.abs(res.H))), args.units, unit_factor(args)
    extra = (
        ""
        if res.coordinates_kept is None
        else f"; {res.coordinates_kept} modes, error estimate {res.error_estimate:.2e}"
    )
    print(
        f"{args.method} FRF {args.input} -> {args.output} at {res.speed / f:g} {u}: largest |H| = {abs(res.H[k]):.4e} "
        f"at {res.freqs[k] / f:.2f} {u}{extra}"
    )
    return 0


def cmd_critical(args) -> int:
    import numpy as np

    from symrotor.analysis.critical import critical_speed_map, critical_speeds

    rotor = load(args.rotor)
    with outputs(args, [args.rotor], ("plot",)) as out:
        slope = parse_float(args.slope, "--slope", positive=True)
        top = (
            None
            if args.max_speed is None
            else parse_float(args.max_speed, "--max-speed", positive=True) * unit_factor(args)
        )
        cs = critical_speeds(rotor, slope, top, args.modes or 8, crack_state=args.crack_state)
        doc = cs.as_dict()
        if args.map:
            stiff = np.logspace(5, 10, 11)
            doc["map"] = critical_speed_map(rotor, stiff, top or 2 * abs(rotor.speed), args.modes or 8)
            if args.plot:
                from symrotor.plots import critical_map_figure

                save_plot(
                    out, "--plot", critical_map_figure(doc["map"], f"Critical speed map: {title_name(args.rotor)}")
                )
        elif args.plot:
            raise InputError("--plot", args.plot, "goes with --map (the critical speed map)")
        out.commit()
    if args.json:
        doc = in_units(doc, args)
        if "map" in doc:  # speeds of each stiffness
            doc["map"]["critical_speeds"] = [
                [s / unit_factor(args) for s in row] for row in doc["map"]["critical_speeds"]
            ]
        emit(doc)
        return 0
    other = "rpm" if args.units == "rad/s" else "rad/s"
    for c in cs:
        print(
            f"{c.speed / unit_factor(args):12.3f} {args.units} ({c.speed / UNIT_FACTORS[other]:10.1f} {other})  "
            f"mode {c.mode}  {c.whirl}"
        )
    return 0


def register(sub) -> None:
    u = sub.add_parser(
        "unbalance",
        help="steady unbalance response over speed (Bode, polar, peaks per API 684)",
        epilog="example: symrotor unbalance ROTOR.toml --speeds 100:4000:200 --nodes 13 --plot bode.png",
    )
    u.add_argument("rotor", help="rotor TOML file with disk unbalances")
    u.add_argument("--speeds", required=True, help="START:STOP:N [--units], increasing")
    add_units(u)
    add_crack_state(u)
    u.add_argument("--nodes", help="nodes to report, comma-separated (default: the unbalanced nodes)")
    u.add_argument(
        "--unbalance",
        action="append",
        help="NODE:MAG:PHASE, a point unbalance [kg m, deg] at any node, added to the file's disk unbalances (repeatable)",
    )
    u.add_argument("--plot", help="Bode PNG (amplitude and phase against speed)")
    u.add_argument("--polar", help="polar PNG")
    u.add_argument("--json", action="store_true", help="print one JSON document")
    u.set_defaults(func=cmd_unbalance)

    f = sub.add_parser(
        "frf",
        help="frequency response function (receptance) between two DOFs",
        epilog="example: symrotor frf ROTOR.toml --input 13:v --output 1:v --freqs 10:5000:500",
    )
    f.add_argument("rotor", help="rotor TOML file")
    f.add_argument("--input", required=True, help="NODE:DOF of the force")
    f.add_argument("--output", required=True, help="NODE:DOF of the response")
    f.add_argument("--freqs", required=True, help="START:STOP:N [--units], increasing")
    f.add_argument("--speed", help="spin speed [--units] (default: the file's)")
    add_units(f)
    add_crack_state(f)
    f.add_argument("--method", choices=["full", "reduced"], default="full", help="full order or complex modes")
    f.add_argument("--tol", default="0.01", help="reduced: largest relative error at the check frequencies")
    f.add_argument("--plot", help="PNG of magnitude and phase")
    f.add_argument("--json", action="store_true", help="print one JSON document")
    f.set_defaults(func=cmd_frf)

    c = sub.add_parser(
        "critical",
        help="critical speeds (whirl frequency = slope x spin), forward and backward",
        epilog="example: symrotor critical examples/ex53_nelson_mcvaugh_uncracked.toml --max-speed 8000",
    )
    c.add_argument("rotor", help="rotor TOML file")
    c.add_argument("--slope", default="1", help="excitation order S (1: unbalance, 2: a cracked rotor's 2X)")
    c.add_argument("--max-speed", help="highest spin speed [--units] (default: 2 x the file's speed)")
    add_units(c)
    add_crack_state(c)
    c.add_argument("--modes", type=int, default=None, help="Campbell branches searched (default 8)")
    c.add_argument("--map", action="store_true", help="also the undamped critical speed map over bearing stiffness")
    c.add_argument("--plot", help="PNG of the map (with --map)")
    c.add_argument("--json", action="store_true", help="print one JSON document")
    c.set_defaults(func=cmd_critical)
