"""The reliability contract, class by class: a user's files are never destroyed, every bad input
is one line `symrotor: error: ...` with exit status 2, resources are bounded, and a fuzzer
holds the contract over random rotor files and arguments."""

from __future__ import annotations

import os
import shutil
import stat
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symrotor.cli import main
from tests.conftest import EXAMPLES

EX51 = EXAMPLES / "ex51_uniform_ss.toml"
EX53 = EXAMPLES / "ex53_nelson_mcvaugh_cracked.toml"


def one_error(capsys, status: int, expected: str = "") -> str:
    err = capsys.readouterr().err.strip().splitlines()
    lines = [e for e in err if not e.startswith("symrotor: warning:")]
    assert status == 2, err
    assert len(lines) == 1 and lines[0].startswith("symrotor: error: "), err
    assert expected in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def rotor(tmp_path) -> Path:
    p = tmp_path / "R.toml"
    shutil.copy(EX51, p)
    return p


# ---- outputs never destroy inputs or earlier results ------------------------------------------


@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_an_output_that_is_the_input_is_refused(rotor, tmp_path, capsys, how):
    before = rotor.read_bytes()
    target = rotor
    if how == "symlink":
        target = tmp_path / "link.png"
        target.symlink_to(rotor)
    elif how == "hardlink":
        target = tmp_path / "hard.png"
        os.link(rotor, target)
    one_error(capsys, main(["modal", str(rotor), "--plot", str(target)]), "is the input file")
    one_error(
        capsys,
        main(
            ["response", str(rotor), "--force", "step:4:v:1", "--t-end", "0.01", "--dt", "1e-3", "--out", str(target)]
        ),
        "is the input file",
    )
    assert rotor.read_bytes() == before


def short_response(rotor, *extra: str) -> list[str]:
    """The arguments of a 10 ms response of `rotor` (a step at node 4), then `extra`."""
    return ["response", str(rotor), "--force", "step:4:v:1", "--t-end", "0.01", "--dt", "1e-3", *extra]


def test_devices_and_duplicate_outputs_are_refused(rotor, tmp_path, capsys):
    one_error(capsys, main(["modal", str(rotor), "--plot", "/dev/null"]), "not a regular file")
    same = str(tmp_path / "x.csv")
    one_error(
        capsys,
        main(short_response(rotor, "--out", same, "--plot", same)),
        "is also the output of --out",
    )


def test_a_failed_command_replaces_no_earlier_output(rotor, tmp_path, capsys):
    keep = tmp_path / "keep.csv"
    keep.write_text("earlier result\n")
    args = ["response", str(rotor), "--force", "step:4:v:1", "--t-end", "0.01", "--dt", "1e-3", "--out", str(keep)]
    one_error(capsys, main(args + ["--plot", str(tmp_path / "missing" / "p.png")]), "does not exist")
    assert keep.read_text() == "earlier result\n"
    # a failure during the work (after the outputs were checked) leaves it too
    one_error(
        capsys,
        main(
            args[:-6] + ["--t-end", "0.01", "--dt", "1e-3", "--method", "reduced", "--modes", "0", "--out", str(keep)]
        ),
        "--modes",
    )
    assert keep.read_text() == "earlier result\n"
    assert main(args) == 0 and "\nt,n1_v" in keep.read_text() and keep.read_text().startswith("# symrotor: speed")
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".keep.csv.")]


def test_temporary_files_of_a_killed_run_are_removed(rotor, tmp_path):
    stale = tmp_path / ".f.csv.999999999.abc.symrotor-part"  # a pid that cannot be running
    stale.write_text("partial")
    live = tmp_path / f".f.csv.{os.getpid()}.abc.symrotor-part"
    live.write_text("being written")
    assert main(short_response(rotor, "--out", str(tmp_path / "f.csv"))) == 0
    assert not stale.exists() and live.exists()


def test_plot_names_with_mathtext_are_written(tmp_path):
    r = tmp_path / "a$\\frac$b.toml"
    shutil.copy(EX51, r)
    out = tmp_path / "$x^$.png"
    assert main(["modal", str(r), "--plot", str(out), "--modes", "2"]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"


# ---- inputs that must not hang, crash or compute nonsense -----------------------------------------


def test_fifo_and_devices_as_rotor_files(tmp_path, capsys):
    fifo = tmp_path / "r.toml"
    os.mkfifo(fifo)
    one_error(capsys, main(["modal", str(fifo)]), "not a regular file")
    one_error(capsys, main(["modal", "/dev/zero"]), "not a regular file")


def test_unreadable_file(tmp_path, capsys):
    if os.geteuid() == 0:
        pytest.skip("root reads every file")
    p = tmp_path / "r.toml"
    shutil.copy(EX51, p)
    p.chmod(0)
    one_error(capsys, main(["modal", str(p)]), "cannot be read")


@pytest.mark.parametrize(
    "text,expected",
    [
        ("x = " + "[" * 5000 + "]" * 5000, "nested too deeply"),
        ("bad\nkey = 1", "TOML syntax error"),
    ],
)
def test_malformed_toml(tmp_path, capsys, text, expected):
    p = tmp_path / "r.toml"
    p.write_text(text)
    one_error(capsys, main(["modal", str(p)]), expected)


@pytest.mark.parametrize(
    "old,new,expected",
    [
        ("speed = 400.0", "speed = 1" + "0" * 400, "too large"),
        ("E = 2.068e11", "E = 1e308", "physical range"),
        ("rho = 7833.0", "rho = 1e-300", "physical range"),
        ("length = 1.27", "length = 5e-324", "physical range"),
        ("n_elements = 6", "n_elements = 100000000", "at most"),
        (
            'dofs = ["v", "w"]',
            'dofs = ["v", "w"]\n[[disk]]\nnode = 3\nmass = 1e308\nIp = 1.0\nId = 1.0',
            "physical range",
        ),
    ],
)
def test_physically_impossible_numbers(tmp_path, capsys, old, new, expected):
    p = tmp_path / "r.toml"
    p.write_text(EX51.read_text().replace(old, new))
    one_error(capsys, main(["modal", str(p)]), expected)


def test_control_characters_in_keys_do_not_forge_lines(tmp_path, capsys):
    p = tmp_path / "r.toml"
    p.write_text(EX51.read_text() + '\n"evil\\nsymrotor: error: forged\\u001b[31m" = 1\n')
    line = one_error(capsys, main(["modal", str(p)]), "unknown key")
    assert "\x1b" not in line and "\\n" in line


def test_impossible_models(tmp_path, capsys):
    held = tmp_path / "held.toml"
    text = EX51.read_text().replace("n_elements = 6", "n_elements = 1").replace("node = 7", "node = 2")
    text = text.replace('dofs = ["v", "w", "phi"]', 'dofs = ["v", "w", "beta", "gamma", "phi"]')
    held.write_text(text.replace('dofs = ["v", "w"]', 'dofs = ["v", "w", "beta", "gamma", "phi"]'))
    one_error(capsys, main(["modal", str(held)]), "every DOF is held")
    one_error(capsys, main(["static", str(EX51), "--force", "1:v:100"]), "held by a support")
    one_error(
        capsys,
        main(["response", str(EX51), "--force", "step:7:v:1", "--t-end", "0.01", "--dt", "1e-3"]),
        "held by a support",
    )


def test_resource_bounds(capsys):
    one_error(capsys, main(["campbell", str(EX51), "--speeds", "0:4000:100000000"]), "more than")
    one_error(
        capsys, main(["response", str(EX53), "--force", "step:13:v:1", "--t-end", "20", "--dt", "1e-5"]), "at most"
    )
    one_error(
        capsys,
        main(
            [
                "sweep",
                str(EX51),
                "--crack-x",
                "0.1:0.5:2",
                "--depth",
                "0.1:0.3:2",
                "--workers",
                "0",
                "--out",
                "/tmp/never.parquet",
            ]
        ),
        "--workers",
    )


def test_command_line_errors_are_one_line(capsys):
    one_error(capsys, main(["modal"]), "the following arguments are required")
    one_error(capsys, main(["nosuchcommand"]), "invalid choice")
    one_error(
        capsys,
        main(["response", str(EX51), "--force", "step:4:v:1", "--t-end", "0.1", "--dt", "-1e-5"]),
        "--dt: -1e-5: must be > 0",
    )


@pytest.mark.parametrize(
    "var,value", [("SYMROTOR_KERNEL", "fast"), ("SYMROTOR_BLAS_THREADS", "many"), ("SYMROTOR_PORTABLE_KERNEL", "maybe")]
)
def test_invalid_environment_values(monkeypatch, capsys, var, value):
    monkeypatch.setenv(var, value)
    one_error(capsys, main(["modal", str(EX51)]), var)


def test_cache_that_is_a_file(monkeypatch, tmp_path, capsys):
    f = tmp_path / "cache"
    f.write_text("")
    monkeypatch.setenv("SYMROTOR_CACHE", str(f))
    one_error(capsys, main(["modal", str(EX51)]), "SYMROTOR_CACHE")


def test_a_new_cache_is_private_at_every_level_it_creates(tmp_path):
    """SYMROTOR_CACHE=a/b/c under a permissive umask: a, b and c are all made 0700 (mkdir -p
    would give the parents 0777 & ~umask); a folder that existed keeps its mode."""
    from symrotor.paths import make_private_dir

    old = os.umask(0o000)
    try:
        make_private_dir(tmp_path / "a" / "b" / "c")
    finally:
        os.umask(old)
    for level in ("a", "a/b", "a/b/c"):
        assert stat.S_IMODE(os.stat(tmp_path / level).st_mode) == 0o700, level


def test_a_cache_writable_by_others_is_used_with_one_warning(tmp_path):
    from symrotor.paths import make_private_dir

    open_cache = tmp_path / "shared"
    open_cache.mkdir()
    os.chmod(open_cache, 0o777)
    with pytest.warns(UserWarning, match="writable by others: only files you own") as said:
        make_private_dir(open_cache)
        make_private_dir(open_cache)
    assert len(said) == 1
    assert stat.S_IMODE(os.stat(open_cache).st_mode) == 0o777  # the user's folder is not changed


def test_unstable_rotor_warns_and_stops_before_overflow(tmp_path, capsys):
    p = tmp_path / "unstable.toml"
    p.write_text(EX53.read_text().replace("kyz = -8.756e6", "kyz = 5e7").replace("kzy = -8.756e6", "kzy = -5e7"))
    status = main(["response", str(p), "--force", "step:13:v:1", "--t-end", "5", "--dt", "1e-3"])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert any(e.startswith("symrotor: warning:") and "unstable" in e and "log dec" in e for e in err), err
    assert err[-1].startswith("symrotor: error:") and "unstable" in err[-1]


_BLOCKED = """
import sys
import signal
signal.signal(signal.SIGINT, signal.default_int_handler)  # as at a terminal, even if started ignoring it
import symrotor.analysis.campbell as cb
from symrotor.cli import main
from tqdm import tqdm

def blocked(*args, **kwargs):
    bar = tqdm(total=10, desc="campbell", file=sys.stderr)  # a bar's line, left open
    bar.update(3)
    bar.refresh()
    print("", file=sys.stderr, end="", flush=True)
    sys.stdout.write("ready\\n")
    sys.stdout.flush()
    sys.stdin.read()  # blocks until the test interrupts

cb.campbell = blocked
sys.exit(main(["campbell", sys.argv[1], "--speeds", "0:4000:20"]))
"""


def test_interrupt_exits_130_in_one_line():
    """The child blocks on a pipe the test holds, with a progress bar on its stderr, until
    SIGINT: exit 130 and one line on a line of its own (not glued to the bar)."""
    from tests.conftest import interrupted

    status, err = interrupted(_BLOCKED, str(EX53), timeout=60)
    assert status == 130, err
    lines = [e for e in err.replace("\r", "\n").splitlines() if "symrotor:" in e]
    assert lines == ["symrotor: error: interrupted"] and "Traceback" not in err, err


def test_public_functions_stay_callable_after_use():
    import symrotor

    rotor = symrotor.load_rotor(EX51)
    for _ in range(2):
        M, G, K, C = symrotor.assemble(rotor)
        res = symrotor.response(rotor, [], 0.01, 1e-3)
        assert M.shape == K.shape and res.displacement.shape[0] == 11
        assert symrotor.modal(rotor).modes and callable(symrotor.static) and callable(symrotor.campbell)
        import symrotor.assembly  # noqa: F401
        import symrotor.transient  # noqa: F401


# ---- the contract fuzzer ---------------------------------------------------------------------------

EDGE = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5e-324, 1e-300, 1e308, -1.0, 1e20]),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.text(max_size=5),
    st.booleans(),
    st.lists(st.floats(-10, 10), max_size=3),
)


def _mutations():
    keys = [
        ("speed",),
        ("materials", "steel", "E"),
        ("materials", "steel", "rho"),
        ("materials", "steel", "nu"),
        ("shaft", 0, "length"),
        ("shaft", 0, "n_elements"),
        ("shaft", 0, "outer_diameter"),
        ("support", 0, "node"),
        ("support", 1, "dofs"),
        ("extra",),
    ]
    return st.lists(st.tuples(st.sampled_from(keys), EDGE), min_size=1, max_size=3)


def _apply(d: dict, path: tuple, value) -> None:
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value


COMMANDS = st.sampled_from(
    [
        ["modal", "{R}", "--modes", "2", "--json"],
        ["static", "{R}", "--force", "4:v:1e3", "--json"],
        ["campbell", "{R}", "--speeds", "0:100:2", "--modes", "2", "--json"],
        ["response", "{R}", "--force", "step:4:v:1", "--t-end", "0.002", "--dt", "1e-3", "--out", "{D}/o.csv"],
    ]
)


# CI runs 20 cases; the benchmark's long profile sets SYMROTOR_FUZZ_EXAMPLES (benchmarks/suite.py).
FUZZ_EXAMPLES = int(os.environ.get("SYMROTOR_FUZZ_EXAMPLES", "20"))


@settings(max_examples=FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutations=_mutations(), command=COMMANDS)
def test_contract_fuzzer(tmp_path_factory, capsys, mutations, command):
    """Exit 0 with output, or exit 2 with exactly one error line; no traceback; no file but the
    named outputs changes."""
    import tomllib

    import tomli_w

    d = tomllib.loads(EX51.read_text())
    for path, value in mutations:
        _apply(d, path, value)
    folder = tmp_path_factory.mktemp("fuzz")
    r = folder / "r.toml"
    try:
        r.write_text(tomli_w.dumps(d))
    except (TypeError, ValueError):
        return  # not representable as TOML (e.g. NaN keys): nothing to feed
    before = r.read_bytes()
    args = [a.replace("{R}", str(r)).replace("{D}", str(folder)) for a in command]
    status = main(args)
    captured = capsys.readouterr()
    errors = [e for e in captured.err.strip().splitlines() if e and not e.startswith("symrotor: warning:")]
    assert "Traceback" not in captured.err
    if status == 0:
        assert not errors, errors
        assert captured.out or (folder / "o.csv").exists()
    else:
        assert status == 2, captured.err
        assert len(errors) == 1 and errors[0].startswith("symrotor: error: "), errors
    assert r.read_bytes() == before
    assert sorted(p.name for p in folder.iterdir()) in (["r.toml"], ["o.csv", "r.toml"])


def test_assembly_refuses_what_does_not_fit_in_memory():
    """Estimated before the work (2 kB per element, measured), named by the key to change;
    10^6 elements fit in 8 GiB, 2 * 10^6 (the schema's limit) not in 2 GiB."""
    from symrotor.assembly import check_memory
    from symrotor.model import InputError
    from symrotor.verify import ss_shaft

    with pytest.raises(InputError, match="n_elements") as err:
        check_memory(ss_shaft(2_000_000), available=2 * 1024**3)
    assert "GiB" in str(err.value) and err.value.key == "shaft"
    check_memory(ss_shaft(1_000_000), available=8 * 1024**3)
    check_memory(ss_shaft(1000), available=8 * 1024**3)


def test_free_memory_is_read_without_leaving_the_file_open():
    """The fuzzer's long profile found /proc/meminfo left open (a ResourceWarning at exit)."""
    import gc
    import warnings

    from symrotor.assembly import available_memory

    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", ResourceWarning)
        available_memory()
        gc.collect()
    assert not [w for w in seen if issubclass(w.category, ResourceWarning)]


def test_time_varying_model_refuses_what_does_not_fit_in_memory():
    """Its parts are dense n_free^2 matrices: 20 000 free DOFs need tens of GiB."""
    from symrotor.model import InputError, load_rotor
    from symrotor.transient.varying_system import check_dense_parts

    rotor = load_rotor(EX53)
    with pytest.raises(InputError, match="n_elements") as err:
        check_dense_parts(rotor, 20_000, available=24 * 1024**3)
    assert err.value.key == "shaft" and "GiB" in str(err.value)
    check_dense_parts(rotor, 95, available=24 * 1024**3)


def test_modal_analysis_refuses_what_does_not_fit_in_memory():
    """Measured (with a margin) 0.4 GB + 4.3 kB per element + 0.33 kB per element and mode:
    10^6 elements and 10 modes need about 7.5 GiB, refused on an 8 GiB machine (80 % of it
    free) before the work, naming n_elements; 10^5 elements pass."""
    from symrotor.analysis.modal import MODAL_BYTES_FIXED, MODAL_BYTES_PER_ELEMENT, MODAL_BYTES_PER_MODE
    from symrotor.assembly import check_work
    from symrotor.model import InputError

    def per(n: int) -> float:
        return MODAL_BYTES_PER_ELEMENT + 10 * MODAL_BYTES_PER_MODE + MODAL_BYTES_FIXED / n

    with pytest.raises(InputError, match="n_elements") as err:
        check_work("r.toml", 1_000_000, per(1_000_000), "solve for their modes", available=8 * 1024**3)
    assert err.value.key == "shaft" and "7.5 GiB" in str(err.value)
    check_work("r.toml", 100_000, per(100_000), "solve for their modes", available=8 * 1024**3)
    check_work("r.toml", 1_000_000, per(1_000_000), "solve for their modes", available=10 * 1024**3)


def test_eigensolver_failure_is_one_line_naming_the_rotor(capsys, monkeypatch):
    """A model the eigensolvers cannot resolve ends in one line with exit status 2 (it had been
    an 'internal error', status 1), naming the rotor file."""
    import symrotor.analysis.modal as modal_module
    from symrotor.analysis.eigensolve import EigenError

    def fail(*args, **kwargs):
        raise EigenError("Arnoldi did not converge for 8 eigenpairs near -1.0")

    monkeypatch.setattr(modal_module, "nearest", fail)
    err = one_error(capsys, main(["modal", str(EX51), "--modes", "2"]), "eigensolver failed")
    assert str(EX51) in err


def test_outputs_respect_the_umask_and_keep_an_existing_file_s_mode(tmp_path):
    import stat as st

    from symrotor.io import write_text

    old = os.umask(0o077)
    try:
        write_text(tmp_path / "new.txt", "x\n")
        assert st.S_IMODE((tmp_path / "new.txt").stat().st_mode) == 0o600  # 0666 less the umask
        os.umask(0o022)
        private = tmp_path / "private.txt"
        private.write_text("old\n")
        private.chmod(0o600)
        write_text(private, "new\n")
        assert private.read_text() == "new\n" and st.S_IMODE(private.stat().st_mode) == 0o600
        write_text(tmp_path / "open.txt", "x\n")
        assert st.S_IMODE((tmp_path / "open.txt").stat().st_mode) == 0o644
    finally:
        os.umask(old)


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["campbell", "{r}", "--speeds", "-1000:-100:3", "--json"], None),  # a negative range after a space
        (
            ["response", "{r}", "--force", "step:3:v:1", "--t-end", "0.01", "--dt", "1e-4", "--modes", "3"],
            "--modes: 3: goes with --method reduced",
        ),
        (["response", "{r}", "--force", "step:3:v:1e300", "--t-end", "0.01", "--dt", "1e-4"], "--force"),
        (["frf", "{r}", "--input", "3:v", "--output", "3:v", "--freqs", "1:10:3", "--speed", "1e300"], "--speed"),
        (["unbalance", "{u}", "--speeds", "1e300:2e300:3"], "--speeds"),
    ],
)
def test_every_cause_is_named_right(argv, expected, capsys):
    from tests.conftest import EXAMPLES

    paths = {"{r}": str(EXAMPLES / "ex51_uniform_ss.toml"), "{u}": str(EXAMPLES / "ex53_nelson_mcvaugh_unbalance.toml")}
    status = main([paths.get(a, a) for a in argv])
    err = capsys.readouterr().err.strip().splitlines()
    if expected is None:
        assert status == 0, err
        return
    assert status == 2 and len(err) == 1 and err[0].startswith(f"symrotor: error: {expected}"), err


@pytest.mark.parametrize(
    ("edit", "key"),
    [({"Ip": 0.01, "Id": 0.004}, "disk[0].Ip"), ({"eccentricity": 0.03}, "shaft[0].eccentricity")],
)
def test_impossible_disks_and_eccentricities_are_refused(edit, key):
    from symrotor.model import InputError, Rotor

    d = {
        "materials": {"s": {"E": 2e11, "rho": 7800.0, "nu": 0.3}},
        "shaft": [{"length": 1.0, "outer_diameter": 0.05, "material": "s", "n_elements": 4}],
        "disk": [{"node": 3, "mass": 2.0, "Ip": 0.002, "Id": 0.0011}],
        "support": [{"node": 1, "dofs": ["v", "w", "phi"]}, {"node": 5, "dofs": ["v", "w"]}],
    }
    if "Ip" in edit:
        d["disk"][0].update(edit)
    else:
        d["shaft"][0].update(edit)
    with pytest.raises(InputError, match=key.replace("[", r"\[").replace("]", r"\]")):
        Rotor.from_dict(d)


def test_a_long_output_name_is_written(tmp_path):
    """A 240-character --plot name: its temporary stays within NAME_MAX (it failed after the
    computation)."""
    from symrotor.io import write_text

    target = tmp_path / ("p" * 236 + ".png")
    write_text(target, "x\n")
    assert target.read_text() == "x\n" and not [p for p in tmp_path.iterdir() if p != target]


def test_a_full_disk_is_named_not_an_internal_error(tmp_path, monkeypatch, capsys):
    import errno

    import symrotor.io as sio

    def full(tmp, target):
        raise OSError(errno.ENOSPC, "No space left on device", str(target))

    monkeypatch.setattr(sio, "commit", full)
    status = main(["campbell", str(EX53), "--speeds", "0:100:2", "--modes", "2", "--plot", str(tmp_path / "c.png")])
    err = [e for e in capsys.readouterr().err.splitlines() if e.startswith("symrotor:")]
    assert status == 2 and len(err) == 1 and "no space left to write it" in err[0] and "c.png" in err[0], err
    assert not list(tmp_path.iterdir())  # nothing written, no temporary left


def test_sweep_modes_beyond_the_model_and_a_short_tracked_record_name_their_options(tmp_path, capsys):
    from tests.conftest import EXAMPLES

    pytest.importorskip("distributed")
    rotor = EXAMPLES / "ex51_uniform_ss.toml"
    out = tmp_path / "s.parquet"
    status = main(
        ["sweep", str(rotor), "--crack-x", "0.2:0.8:2", "--depth", "0.2:0.3:2", "--modes", "10000", "--out", str(out)]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and err[-1].startswith("symrotor: error: --modes: 10000: the rotor has") and not out.exists()
    csv = tmp_path / "r.csv"
    unb = EXAMPLES / "ex53_nelson_mcvaugh_unbalance.toml"
    assert main(["response", str(unb), "--t-end", "0.05", "--dt", "1e-4", "--out", str(csv)]) == 0
    capsys.readouterr()
    assert main(["spectrum", str(csv), "--node", "5", "--dof", "v", "--speed-profile", "300:300"]) == 2
    assert capsys.readouterr().err.startswith("symrotor: error: --speed-profile: 300:300:")
