"""The Python API keeps the CLI's contract: every public function checks its arguments on
entry and raises InputError naming the parameter; results are saved as standard JSON, never
over an input, and loaded strictly (symrotor.checks, symrotor.results)."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import symrotor
from symrotor.errors import InputError
from symrotor.results import Result
from tests.conftest import EXAMPLES

NM = EXAMPLES / "ex53_nelson_mcvaugh_cracked.toml"
SS = EXAMPLES / "ex51_uniform_ss.toml"


@pytest.fixture(scope="module")
def rotor():
    return symrotor.load_rotor(SS)


@pytest.mark.parametrize(
    ("call", "param", "text"),
    [
        (lambda r: symrotor.modal(r, speed="2000"), "speed", "expected a number"),
        (lambda r: symrotor.modal(r, speed=float("nan")), "speed", "finite"),
        (lambda r: symrotor.modal(r, speed=True), "speed", "expected a number"),
        (lambda r: symrotor.modal(r, speed=1e300), "speed", "in [-1e+07, 1e+07]"),
        (lambda r: symrotor.modal(r, n_modes=-3), "n_modes", "must be in 1..10000"),
        (lambda r: symrotor.modal(r, n_modes=0), "n_modes", "must be in 1..10000"),
        (lambda r: symrotor.modal(r, n_modes=2.5), "n_modes", "expected an integer"),
        (lambda r: symrotor.modal(None), "rotor", "expected a Rotor"),
        (lambda r: symrotor.campbell(r, []), "speeds", "is empty"),
        (lambda r: symrotor.campbell(r, [0.0, float("inf")]), "speeds", "finite"),
        (lambda r: symrotor.campbell(r, "0:100:3"), "speeds", "expected an array"),
        (lambda r: symrotor.static(r, [(3, "v", float("nan"))]), "forces", "finite"),
        (lambda r: symrotor.static(r, [(99, "v", 1.0)]), "forces", "node 99 does not exist"),
        (lambda r: symrotor.static(r, [(3, "x", 1.0)]), "forces", "unknown DOF"),
        (lambda r: symrotor.static(r, [(3, "v")]), "forces", "expected (node, dof, amplitude)"),
        (lambda r: symrotor.response(r, [_load("step", 99)], 0.01, 1e-4), "loads", "node 99 does not exist"),
        (lambda r: symrotor.response(r, [("step", 3, "v", 1.0)], 0.01, 1e-4), "loads", "expected a Load"),
        (lambda r: symrotor.response(r, [], -1.0, 1e-4), "t_end", "must be > 0"),
        (lambda r: symrotor.response(r, [], 0.01, 1e-4, method="fast"), "method", "expected one of"),
        (lambda r: symrotor.response(r, [], 0.01, 1e-4, start="moving"), "start", "expected one of"),
        (lambda r: symrotor.response(r, [], 0.01, 1e-4, speed_profile=(0.0,)), "speed_profile", "expected (W0, W1)"),
        (lambda r: symrotor.critical_speeds(r, slope=0.0), "slope", "must be > 0"),
        (lambda r: symrotor.critical_speeds(r, max_speed=float("nan")), "max_speed", "finite"),
        (lambda r: symrotor.stability(r, [0.0, 100.0]), "speeds", "in (0, 1e+07]"),
        (lambda r: symrotor.periodic(r, [100.0], node=99), "node", "node 99 does not exist"),
        (lambda r: symrotor.frf(r, (99, "v"), (3, "v"), [1.0, 2.0]), "inp", "node 99 does not exist"),
        (lambda r: symrotor.frf(r, (3, "v"), (3, "v"), [2.0, 1.0]), "freqs", "must be increasing"),
        (lambda r: symrotor.unbalance_response(r, [1.0], nodes=[0]), "nodes", ">= 1"),
        (lambda r: symrotor.sensitivity(r, n_modes=True), "n_modes", "expected an integer"),
        (lambda r: symrotor.frf(r, (3, "v"), (3, "v"), [1.0, 2.0], tol=0.5), "tol", "must be in (0, 0.5)"),
        (lambda r: symrotor.response(r, [], 0.01, 1e-4, method="reduced", tol=0.5), "tol", "must be in (0, 0.5)"),
    ],
)
def test_public_functions_name_the_bad_parameter(rotor, call, param, text):
    with pytest.raises(InputError) as info:
        call(rotor)
    assert info.value.source == param and text in info.value.problem, str(info.value)


def _load(kind: str, node: int = 3, dof: str = "v", amp: float = 1.0):
    from symrotor.transient import Load

    return Load(kind, node, dof, amp)


@pytest.mark.parametrize(
    ("args", "text"),
    [
        (("ramp", 3, "v", 1.0), "expected one of"),
        (("step", 0, "v", 1.0), "must be >= 1"),
        (("step", 3, "q", 1.0), "unknown DOF"),
        (("step", 3, "v", 1e300), "physical range"),
        (("step", 3, "v", float("nan")), "finite"),
        (("harmonic", 3, "v", 1.0, -5.0), ">= 0"),
    ],
)
def test_a_load_checks_its_fields(args, text):
    from symrotor.transient import Load

    with pytest.raises(InputError, match="loads") as info:
        Load(*args)
    assert text in info.value.problem


@pytest.mark.parametrize(
    ("kw", "param", "text"),
    [
        ({"length": -0.1}, "length", "must be in [1e-06, 10000] [m]"),
        ({"crack_x": float("nan"), "crack_compliance": 1e-6}, "crack_x", "finite"),
        ({"crack_x": 0.5, "crack_compliance": 1e-6}, "crack_x", "must lie in the element"),
        ({"crack_compliance": -1e-6, "crack_x": 0.05}, "crack_compliance", "in [0, 1000]"),
        ({"inner_diameter": (0.06, 0.06)}, "inner_diameter", "smaller than outer_diameter"),
        ({"eccentricity": 0.03}, "eccentricity", "outer radius"),
        ({"E": True}, "E", "expected a number"),
        ({"outer_diameter": "0.05"}, "outer_diameter", "expected (left, right)"),
    ],
)
def test_element_refuses_what_is_not_an_element(kw, param, text):
    base = {"E": 2.068e11, "G": 7.95e10, "rho": 7833.0, "length": 0.1, "outer_diameter": (0.05, 0.05)}
    with pytest.raises(InputError) as info:
        symrotor.kernels.element(**(base | kw))
    assert info.value.source == param and text in info.value.problem, str(info.value)


def test_checked_arguments_still_give_the_same_answer(rotor):
    """Valid arguments pass unchanged: numpy scalars and ints are numbers, lists are arrays."""
    a = symrotor.modal(rotor, speed=np.float64(100.0), n_modes=np.int64(3))
    b = symrotor.modal(rotor, speed=100, n_modes=3)
    assert [m.frequency for m in a.modes] == [m.frequency for m in b.modes] and len(a.modes) == 3


# ---- results: save never over an input, load strictly --------------------------------------------


def test_save_refuses_the_rotor_file_it_came_from(tmp_path):
    src = tmp_path / "r.toml"
    src.write_text(SS.read_text())
    rotor = symrotor.load_rotor(src)
    res = symrotor.modal(rotor, n_modes=2)
    for target in (src, rotor.source):
        with pytest.raises(InputError, match="input"):
            res.save(target)
    assert src.read_text() == SS.read_text()
    link = tmp_path / "link.toml"
    link.symlink_to(src)
    with pytest.raises(InputError):
        res.save(link)
    res.save(tmp_path / "m.json")
    back = Result.load(tmp_path / "m.json")
    with pytest.raises(InputError):  # the result file just read is an input now
        back.save(tmp_path / "m.json")


def test_save_writes_standard_json_with_nan_named(tmp_path, rotor):
    from dataclasses import replace

    res = symrotor.modal(rotor, n_modes=2)
    shape = res.modes[0].shape.copy()
    shape[:2] = [complex(np.nan, 1.0), complex(1.0, -np.inf)]
    odd_res = replace(res, modes=[replace(res.modes[0], shape=shape)], nodes=np.array([np.nan, 1.0, -np.inf]))
    path = tmp_path / "nan.json"
    odd_res.save(path)
    json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(f"bare {c}"))
    back = Result.load(path)
    assert np.isnan(back.nodes[0]) and back.nodes[2] == -np.inf
    assert np.isnan(back.modes[0].shape[0].real) and back.modes[0].shape[1].imag == -np.inf
    bad = replace(res, speed=float("nan"))  # written, but a NaN speed is refused on reading
    bad.save(tmp_path / "nan_speed.json")
    with pytest.raises(InputError, match="ModalResult.speed must be finite"):
        Result.load(tmp_path / "nan_speed.json")


def _tampered(tmp_path, rotor, edit):
    path = tmp_path / "m.json"
    symrotor.modal(rotor, n_modes=2).save(path)
    doc = json.loads(path.read_text())
    edit(doc["data"])
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    return bad


def _nodes(d):
    return d["nodes"]


@pytest.mark.parametrize(
    ("edit", "text"),
    [
        (lambda d: _nodes(d).update(dtype="S1500000000"), "dtype"),
        (lambda d: _nodes(d).update(dtype="|O"), "dtype"),
        (lambda d: _nodes(d).update(__array__=[10**9, 10**9]), "needs"),
        (lambda d: _nodes(d).update(__array__=[-1]), "shape"),
        (lambda d: _nodes(d).update(data=["a"] * len(_nodes(d)["data"])), "expected a number"),
        (lambda d: d.update(speed="fast"), "ModalResult.speed must be float"),
        (lambda d: d.update(speed={"__float__": "nan"}), "must be finite"),
        (lambda d: d.update(rigid_body_modes=True), "rigid_body_modes"),
        (lambda d: d.update(modes=[1, 2]), "must hold Mode results"),
        (lambda d: d["modes"][0].update(__result__="os.system"), "unknown result type"),
        (lambda d: d.update(speed=json.loads("[" * 60 + "]" * 60)), "nested"),
    ],
)
def test_load_refuses_a_tampered_file(tmp_path, rotor, edit, text):
    bad = _tampered(tmp_path, rotor, edit)
    with pytest.raises(InputError, match="not a symrotor result file") as info:
        Result.load(bad)
    assert text in str(info.value), str(info.value)


def test_load_refuses_bare_nan_and_deep_nesting(tmp_path):
    bad = tmp_path / "nan.json"
    bad.write_text('{"symrotor_result": "ModalResult", "format": 1, "data": NaN}')
    with pytest.raises(InputError, match="bare NaN"):
        Result.load(bad)
    deep = tmp_path / "deep.json"
    deep.write_text('{"symrotor_result": "ModalResult", "format": 1, "data": ' + "[" * 100000 + "]" * 100000 + "}")
    with pytest.raises(InputError, match="nested"):
        Result.load(deep)


def test_every_result_class_is_listed_for_a_fresh_process():
    import importlib
    import pkgutil

    import symrotor

    for info in pkgutil.walk_packages(symrotor.__path__, "symrotor."):  # every module registers its classes
        if not info.name.endswith("__main__"):
            importlib.import_module(info.name)
    from symrotor.results import RESULT_MODULES, registered

    assert set(registered()) - {"Plottable"} == set(RESULT_MODULES)
    for name, cls in registered().items():
        if name in RESULT_MODULES:
            assert cls.__module__ == RESULT_MODULES[name]


# ---- the fuzzer over the Python API ----------------------------------------------------------------

_ANY = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=5),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=3),
    st.tuples(st.integers(-5, 200), st.sampled_from(["v", "w", "phi", "x", ""])),
)
_CALLS = {
    "modal.speed": lambda r, v: symrotor.modal(r, speed=v, n_modes=2),
    "modal.n_modes": lambda r, v: symrotor.modal(r, n_modes=v),
    "campbell.speeds": lambda r, v: symrotor.campbell(r, v, n_modes=2),
    "static.forces": lambda r, v: symrotor.static(r, [v] if isinstance(v, tuple) else v),
    "critical.slope": lambda r, v: symrotor.critical_speeds(r, slope=v, max_speed=2000.0, n_modes=2),
    "frf.inp": lambda r, v: symrotor.frf(r, v, (3, "v"), [10.0, 20.0]),
    "element.length": lambda r, v: symrotor.kernels.element(2e11, 8e10, 7800.0, v, (0.05, 0.05)),
    "element.crack_x": lambda r, v: symrotor.kernels.element(
        2e11, 8e10, 7800.0, 0.1, (0.05, 0.05), crack_x=v, crack_compliance=1e-6
    ),
    "reduce.tol": lambda r, v: symrotor.reduce(r, tol=v),
    "reduce.speed": lambda r, v: symrotor.reduce(r, speed=v, tol=0.05),
    "reduced.dt": lambda r, v: symrotor.reduce(r, tol=0.05).response([], 0.01, v),
}


# CI runs 20 cases; the benchmark's long profile sets SYMROTOR_FUZZ_EXAMPLES (benchmarks/suite.py).
API_FUZZ_EXAMPLES = int(os.environ.get("SYMROTOR_FUZZ_EXAMPLES", "20"))


@settings(max_examples=API_FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(call=st.sampled_from(sorted(_CALLS)), value=_ANY)
def test_api_fuzzer_gives_input_error_or_a_finite_answer(rotor, call, value):
    try:
        out = _CALLS[call](rotor, value)
    except InputError as exc:
        assert exc.source and "\n" not in str(exc)
        return
    data = out.as_dict() if hasattr(out, "as_dict") else {"K": out.K.tolist()} if hasattr(out, "K") else {}
    if isinstance(out, list):
        data = {"items": [c.as_dict() for c in out]}
    json.dumps(data, allow_nan=False, default=lambda o: o.tolist())


def test_speeds_accept_pint_quantities(rotor):
    """ROSS users write Q_(3000, "RPM"): a speed or speed array with units is converted to
    rad/s, and a quantity of another dimension is refused naming the parameter."""
    pint = pytest.importorskip("pint")
    Q_ = pint.UnitRegistry().Quantity
    a = symrotor.modal(rotor, speed=Q_(3000, "rpm"), n_modes=2)
    b = symrotor.modal(rotor, speed=3000 * np.pi / 30, n_modes=2)
    assert a.speed == pytest.approx(b.speed, rel=1e-15) and a.modes[0].frequency == pytest.approx(b.modes[0].frequency)
    c = symrotor.campbell(rotor, Q_([0.0, 600.0], "rpm"), n_modes=2)
    np.testing.assert_allclose(c.speeds, [0.0, 20 * np.pi])
    with pytest.raises(InputError, match="speed: .*cannot be expressed in rad/s"):
        symrotor.modal(rotor, speed=Q_(3, "m"))
