"""The shape of the package: a SymPy-free runtime and one declared element layout."""

from __future__ import annotations

import functools
import subprocess
import sys

import pytest

from tests.conftest import EXAMPLES

# One child process for the checks that need a fresh interpreter (its imports are most of
# their cost): the backend before anything, then the command line's modal and static runs, then
# three Campbell figures; what it saw, one line each.
FRESH = (
    "import sys\n"
    "import matplotlib; before = matplotlib.get_backend()\n"
    "import matplotlib.pyplot as plt\n"
    "import symrotor, symrotor.cli, symrotor.plots\n"
    "from symrotor.cli import main\n"
    f"assert main(['modal', {str(EXAMPLES / 'ex53_nelson_mcvaugh_cracked.toml')!r}, '--modes', '2', '--json']) == 0\n"
    f"assert main(['static', {str(EXAMPLES / 'ex51_uniform_ss.toml')!r}, '--force', '4:v:1', '--json']) == 0\n"
    "bad = sorted(m for m in sys.modules if m == 'sympy' or m.startswith('sympy.'))\n"
    "r = symrotor.load_rotor(symrotor.paths.example('ex51_uniform_ss.toml'))\n"
    "for _ in range(3): symrotor.campbell(r, [0.0, 100.0], n_modes=2).figure()\n"
    "print('sympy', 'SYMPY' if bad else 'CLEAN')\n"
    "print('pyplot', matplotlib.get_backend() == before, len(plt.get_fignums()))\n"
)


@pytest.fixture(scope="module")
def fresh() -> dict[str, list[str]]:
    p = subprocess.run([sys.executable, "-c", FRESH], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return {
        line.split()[0]: line.split()[1:] for line in p.stdout.splitlines() if line.startswith(("sympy ", "pyplot "))
    }


def test_runtime_loads_no_sympy(fresh):
    assert fresh["sympy"] == ["CLEAN"]


def test_spec_is_the_derivation_s_parameter_order():
    from symrotor.derive import symbols as S
    from symrotor.derive.compose import NDOF, OUTPUTS
    from symrotor.spec import ELEMENT, NDN

    assert [str(s) for s in S.INPUT_SYMBOLS] == list(ELEMENT.input_names)
    assert OUTPUTS == ELEMENT.output_names and NDOF == ELEMENT.ndof == 2 * NDN
    assert set(ELEMENT.groups) == {"M", "G", "Gst", "K", "Me_cos", "Me_sin"}
    assert ELEMENT.groups["K"] == ("Ke", "Ks", "Kphi")


def test_no_kernel_column_literals_outside_the_spec():
    """Parameter columns are looked up by name (ELEMENT.index), never written as numbers."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent / "symrotor"
    pattern = re.compile(r"params\[[^\]]*,\s*\d+\s*\]|params\[[^\]]*,\s*\d+:\d+\]|p\[:,\s*\d+\]")
    hits = [
        f"{p.name}:{i}"
        for p in root.rglob("*.py")
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if pattern.search(line)
    ]
    assert not hits, hits


@functools.cache
def _import_graph() -> dict[str, set[str]]:
    """symrotor module -> the symrotor modules it imports, the imports inside functions included
    (a lazy import still ties the two modules together); parsed once for the tests that read
    it (they do not change it)."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "symrotor"
    mods = {}
    for p in root.rglob("*.py"):
        parts = list(p.relative_to(root.parent).with_suffix("").parts)
        mods[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = p
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for m, p in mods.items():
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                targets = [
                    f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in mods else node.module for a in node.names
                ]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                continue
            graph[m] |= {t for t in targets if t in mods and t != m}
    return graph


def test_the_package_imports_have_no_circle():
    """Each module's imports lead only downstream (derive -> generate -> kernels -> model ->
    assemble -> analysis -> transient -> detect / plots / cli): no chain of imports, lazy
    ones included, comes back to where it started."""
    graph = _import_graph()
    assert len(graph) > 50 and graph["symrotor.detect.identify"]  # the graph was read
    done: set[str] = set()

    def visit(m: str, path: list[str]) -> None:
        if m in path:
            raise AssertionError("import circle: " + " -> ".join(path[path.index(m) :] + [m]))
        if m in done:
            return
        for n in sorted(graph[m]):
            visit(n, path + [m])
        done.add(m)

    for m in sorted(graph):
        visit(m, [])


PIPELINE = ("derive", "generate", "kernels", "model", "assembly", "analysis", "transient", "timeperiodic", "detect")
PIPELINE += ("reproduce", "cli")


def test_each_stage_imports_only_the_stages_before_it():
    """The pipeline's stages in order: a module of one stage imports none of a later stage
    (the shared modules, spec, io, plots, results and the like, are outside the order)."""
    stage = {f"symrotor.{s}": i for i, s in enumerate(PIPELINE)}

    def of(module: str) -> int | None:
        return stage.get(".".join(module.split(".")[:2]))

    graph = _import_graph()
    late = [
        f"{m} -> {n}"
        for m, deps in graph.items()
        for n in deps
        if of(m) is not None and of(n) is not None and of(n) > of(m)
    ]
    assert {of(m) for m in graph} >= set(range(len(PIPELINE)))  # every stage was found
    assert not late, late


def test_help_imports_no_numeric_stack():
    """`symrotor --help` and every `symrotor CMD --help` parse without numpy, SciPy, CasADi,
    SymPy or matplotlib: the errors they catch live in the leaf `symrotor.errors`."""
    code = (
        "import sys, contextlib, io\n"
        "from symrotor.cli import build_parser, main\n"
        "cmds = sorted(build_parser()._subparsers._group_actions[0].choices)\n"
        "for argv in [['--help']] + [[c, '--help'] for c in cmds]:\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        assert main(argv) == 0, argv\n"
        "heavy = ('numpy', 'scipy', 'casadi', 'sympy', 'matplotlib')\n"
        "print(len(cmds), sorted(m for m in sys.modules if m.split('.')[0] in heavy))\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    n, loaded = p.stdout.split(" ", 1)
    assert int(n) >= 15 and loaded.strip() == "[]"


def test_errors_module_is_a_leaf():
    graph = _import_graph()
    assert graph["symrotor.errors"] == set()
    assert "symrotor.errors" in graph["symrotor.cli"]


def test_no_subpackage_shadows_a_public_function():
    """`symrotor.periodic` is the function: a subpackage of that name would replace it as
    soon as it was imported."""
    from pathlib import Path

    import symrotor

    root = Path(symrotor.__file__).parent
    packages = {p.name for p in root.iterdir() if (p / "__init__.py").exists()}
    modules = {p.stem for p in root.glob("*.py")}
    clash = (packages | modules) & set(symrotor.__all__) - {"kernels", "results", "checks", "errors"}
    assert not clash, clash


def test_plots_leave_pyplot_and_the_backend_alone(fresh):
    """Figures are plain matplotlib Figures: importing the plots switches no backend, and
    making figures registers none with pyplot (22 plot() calls once left 22 open)."""
    assert fresh["pyplot"] == ["True", "0"]
