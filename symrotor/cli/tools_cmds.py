"""Developer commands: generate, verify, bench."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from symrotor.cli.common import emit
from symrotor.errors import InputError


def cmd_generate(args) -> int:
    from symrotor.generate.writer import check, write
    from symrotor.kernels.loader import toolchain_mismatch
    from symrotor.paths import generated_dir

    out = Path(args.out) if args.out else generated_dir()
    if args.check:
        if not out.is_dir():
            raise InputError("--out", str(out), "is not a folder")
        why = toolchain_mismatch(out)
        if why:
            raise InputError("--check", str(out), why)
        stale = check(out)
        if args.json:
            emit({"directory": str(out), "stale": stale, "up_to_date": not stale})
        elif stale:
            print(
                f"symrotor: {out} is stale: {', '.join(stale)} differ from a fresh generation; run `symrotor generate`",
                file=sys.stderr,
            )
        else:
            print(f"{out}: up to date")
        return 1 if stale else 0
    from symrotor.io import writable_folder

    writable_folder(out, "--out")
    t0 = time.perf_counter()
    files = write(out)
    if args.json:
        emit({"directory": str(out), "files": files, "seconds": time.perf_counter() - t0})
    else:
        print(f"wrote {', '.join(files)} to {out} in {time.perf_counter() - t0:.1f} s")
    return 0


def cmd_verify(args) -> int:
    from symrotor.verify import run_checks

    checks = run_checks(progress=not args.json)
    ok = all(c.passed for c in checks)
    if args.json:
        emit({"checks": [c.as_dict() for c in checks], "pass": ok})
    else:
        for c in checks:
            flag = "PASS" if c.passed else "FAIL"
            print(f"{flag}  {c.name}: {c.value:.6g} (reference {c.reference:.6g}, tol {c.tolerance:g})")
        print(f"{sum(c.passed for c in checks)}/{len(checks)} checks passed")
    return 0 if ok else 1


def cmd_bench(args) -> int:
    import importlib.util

    from symrotor.paths import PROJECT_ROOT

    path = PROJECT_ROOT / "benchmarks" / "suite.py"
    if not path.exists():
        raise InputError("bench", str(path), "the benchmark suite is not installed (a source checkout has it)")
    ross = os.environ.get("ROSS_PYTHON")
    if ross and not (os.path.isfile(ross) and os.access(ross, os.X_OK)):
        raise InputError("ROSS_PYTHON", ross, "is not an executable file (unset it to skip the ROSS baselines)")
    spec = importlib.util.spec_from_file_location("symrotor_bench_suite", path)
    suite = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(suite)
    res = suite.run(quick=args.quick, progress=not args.json)
    if args.json:
        emit(res)
    else:
        print(f"{'benchmark':<72} {'value':>12} {'unit':<4} {'ratio':>8}  baseline")
        for r in res["results"]:
            ratio = "" if r["ratio"] is None else f"{r['ratio']:.2f}"
            print(f"{r['name'][:72]:<72} {r['value']:12.4g} {r['unit']:<4} {ratio:>8}  {r['baseline'] or ''}")
    for f in res.get("failures", []):
        print(f"symrotor: error: benchmark {f['benchmark']} failed: {f['error'].splitlines()[0]}", file=sys.stderr)
    return 1 if res.get("failures") else 0


def register(sub) -> None:
    g = sub.add_parser(
        "generate", help="rederive the element and regenerate generated/", epilog="example: symrotor generate --check"
    )
    g.add_argument("--check", action="store_true", help="exit 1 when generated/ differs from a fresh generation")
    g.add_argument("--out", help="output folder (default: the package's generated/)")
    g.add_argument("--json", action="store_true", help="print one JSON document")
    g.set_defaults(func=cmd_generate)

    v = sub.add_parser(
        "verify",
        help="check the derivation against the paper and closed forms",
        epilog="example: symrotor verify --json",
    )
    v.add_argument("--json", action="store_true", help="print one JSON document")
    v.set_defaults(func=cmd_verify)

    b = sub.add_parser(
        "bench",
        help="benchmarks (ratios against baselines measured in the same run)",
        epilog="example: ROSS_PYTHON=/path/to/python3.13 symrotor bench --quick",
    )
    b.add_argument("--quick", action="store_true", help="smaller sizes, fewer repetitions")
    b.add_argument("--json", action="store_true", help="print one JSON document")
    b.set_defaults(func=cmd_bench)
