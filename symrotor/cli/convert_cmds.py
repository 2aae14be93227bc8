"""Exchange with ROSS: convert a ROSS saved rotor to a symrotor rotor file, and back."""

from __future__ import annotations

from symrotor.cli.common import outputs


def cmd_convert(args) -> int:
    from symrotor.model.ross import convert_text

    with outputs(args, [args.file], ("out",)) as out:
        text, written = convert_text(args.file)
        if args.out:
            out.path("--out").write_text(text, encoding="utf-8")
        out.commit()
    if args.out:
        print(
            f"wrote {args.out} ({'a ROSS rotor file: ross.Rotor.load' if written == 'ross' else 'a symrotor rotor file'})"
        )
    else:
        print(text, end="")
    return 0


def register(sub) -> None:
    c = sub.add_parser(
        "convert",
        help="ROSS saved rotor (.toml) -> symrotor rotor file, or symrotor -> ROSS (by the input's kind)",
        epilog="example: symrotor convert ross_rotor.toml --out rotor.toml; "
        "symrotor convert rotor.toml --out for_ross.toml (then ross.Rotor.load)",
    )
    c.add_argument("file", help="a file saved by ross.Rotor.save, or a symrotor rotor file")
    c.add_argument("--out", help="output TOML file (default: print it)")
    c.set_defaults(func=cmd_convert)
