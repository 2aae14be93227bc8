"""The `symrotor` command line (SPEC §4). Every command has --help; --json prints one document.

One exit path: bad input of any kind is one line `symrotor: error: SOURCE: key: problem` on
stderr with exit status 2; an interrupt exits 130; an internal failure is one line with exit
status 1. Tracebacks only with --debug. Each command lives next to its parser in a module of
its group (analysis, transient, detect, tools).
"""

from __future__ import annotations

import errno
import sys

from symrotor.cli.common import Parser, check_environment, option_name, printable
from symrotor.errors import EigenError, FreeMotionError, InputError, KernelError, UsageError

GROUPS = (
    "analysis_cmds",
    "frequency_cmds",
    "transient_cmds",
    "diagnostics_cmds",
    "detect_cmds",
    "convert_cmds",
    "tools_cmds",
)


def build_parser() -> Parser:
    from importlib import import_module

    from symrotor import __version__

    p = Parser(prog="symrotor", description="Dynamics of rotor-bearing systems with cracked shafts.")
    p.add_argument("--version", action="version", version=f"symrotor {__version__}")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    for group in GROUPS:
        import_module(f"symrotor.cli.{group}").register(sub)
    return p


_NO_SPACE = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG}  # a full disk, a quota, ulimit -f


def _fail(message: str, status: int) -> int:
    start = "\n" if _bar_open() else ""  # a progress bar's line ends without a newline
    print(f"{start}symrotor: error: {printable(message)}", file=sys.stderr)
    return status


def _bar_open() -> bool:
    """True when a progress bar (tqdm) is still shown on stderr: the error starts a new line."""
    tq = sys.modules.get("tqdm")
    try:
        return tq is not None and any(not getattr(b, "disable", True) for b in list(tq.tqdm._instances))
    except Exception:  # noqa: BLE001  (a tqdm without the registry: no bar known)
        return False


def main(argv: list[str] | None = None) -> int:
    import warnings

    def one_line(message, category, filename, lineno, file=None, line=None):
        print(f"symrotor: warning: {printable(message)}", file=sys.stderr)

    argv = sys.argv[1:] if argv is None else argv
    debug = "--debug" in argv
    try:  # the parser imports no numeric stack: an interrupt here is already one line
        args = build_parser().parse_args(argv)
    except UsageError as exc:
        return _fail(str(exc), 2)
    except SystemExit as exc:  # --help, --version
        return int(exc.code or 0)
    except KeyboardInterrupt:
        return _fail("interrupted", 130)
    try:
        check_environment()
        if getattr(args, "modes", None) is not None and not 1 <= args.modes <= 10_000:
            raise InputError("--modes", str(args.modes), "must be in 1..10000")
        with warnings.catch_warnings():
            warnings.simplefilter("default", UserWarning)
            warnings.showwarning = one_line
            return int(args.func(args) or 0)
    except KeyboardInterrupt:
        if debug:
            raise
        return _fail("interrupted", 130)
    except InputError as exc:
        if debug:
            raise
        src = option_name(exc.source)
        return _fail(f"{src}: {exc.key}: {exc.problem}" if exc.key else f"{src}: {exc.problem}", 2)
    except FreeMotionError as exc:
        if debug:
            raise
        return _fail(f"{getattr(args, 'rotor', '')}: {exc}", 2)
    except EigenError as exc:  # a model the eigensolvers cannot resolve: said, not a crash
        if debug:
            raise
        return _fail(f"{getattr(args, 'rotor', '')}: the eigensolver failed: {exc}", 2)
    except KernelError as exc:
        if debug:
            raise
        return _fail(str(exc), 1)
    except OSError as exc:
        if debug:
            raise
        if exc.errno in _NO_SPACE:
            where = exc.filename or "an output"
            return _fail(f"{where}: no space left to write it ({exc.strerror}); nothing was replaced", 2)
        return _fail(f"internal error ({type(exc).__name__}: {exc}); rerun with --debug for the traceback", 1)
    except MemoryError:
        if debug:
            raise
        return _fail("out of memory: reduce the model, the number of samples or the speed range", 2)
    except Exception as exc:  # noqa: BLE001  (the contract: never a traceback without --debug)
        if debug:
            raise
        return _fail(f"internal error ({type(exc).__name__}: {exc}); rerun with --debug for the traceback", 1)


def entry() -> int:
    """The `symrotor` command: `main`, and once interrupted, deaf to further Ctrl-C while the
    process ends (a second one would otherwise escape from the exit handlers as rc -2)."""
    rc = main()
    if rc == 130:
        import signal

        signal.signal(signal.SIGINT, signal.SIG_IGN)
    return rc


__all__ = ["build_parser", "entry", "main"]
