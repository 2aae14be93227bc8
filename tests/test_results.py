"""The result protocol: as_dict, rows / to_frame, plot, save / load (every array kept, complex
too), a short repr; undamped natural frequencies; --units rpm on input and output."""

from __future__ import annotations

import json

import numpy as np
import pytest

from symrotor.analysis.campbell import campbell
from symrotor.analysis.harmonic import frf, unbalance_response
from symrotor.analysis.modal import eigen, modal
from symrotor.assembly import assemble_system
from symrotor.cli import main
from symrotor.model import InputError, load_rotor
from symrotor.results import Result
from symrotor.transient import response
from symrotor.transient.forcing import parse_load
from tests.conftest import EXAMPLES

NM = EXAMPLES / "ex53_nelson_mcvaugh_uncracked.toml"
UNB = EXAMPLES / "ex53_nelson_mcvaugh_unbalance.toml"


@pytest.fixture(scope="module")
def results():
    nm, unb = load_rotor(NM), load_rotor(UNB)
    return {
        "modal": modal(nm, 2000.0, 6),
        "campbell": campbell(nm, np.linspace(0, 3000, 4), 4),
        "unbalance": unbalance_response(unb, np.linspace(500, 3000, 6), [5]),
        "frf": frf(unb, (5, "v"), (11, "v"), np.linspace(100, 3000, 8), 1000.0),
        "response": response(nm, [parse_load("step:5:v:10", nm)], 0.002, 1e-4, "full"),
    }


def _same(a, b) -> None:
    assert type(a) is type(b)
    for name in a.__dataclass_fields__:
        x, y = getattr(a, name), getattr(b, name)
        x, y = (v() if callable(v) else v for v in (x, y))  # a lazy field (velocities) by its value
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y), name
        elif isinstance(x, list) and x and hasattr(x[0], "__dataclass_fields__"):
            for u, v in zip(x, y, strict=True):
                _same(u, v)
        else:
            assert x == y, name


@pytest.mark.parametrize("suffix", ["json", "npz"])
@pytest.mark.parametrize("name", ["modal", "campbell", "unbalance", "frf", "response"])
def test_save_load_round_trip_is_exact(results, name, suffix, tmp_path):
    res = results[name]
    path = tmp_path / f"{name}.{suffix}"
    res.save(path)
    back = Result.load(path)
    _same(res, back)
    assert json.dumps(back.as_dict(), default=float) == json.dumps(res.as_dict(), default=float)
    assert len(repr(res)) < 160 and repr(res).startswith(type(res).__name__ + "(")


def test_a_binary_result_keeps_a_reduced_history_factored_and_loads_in_a_fresh_process(tmp_path):
    """A reduced response saved as .npz keeps its modal factors (not the formed history) and
    loads in a process that imported nothing else, equal to the run; over 4x smaller than
    its JSON (measured 4.8x: the velocities are stored formed). The same process loads a
    modal result's JSON (a class of a module it never imported: `Result.load` once failed
    there)."""
    import subprocess
    import sys

    rotor = load_rotor(UNB)
    res = response(rotor, [], 0.02, 1e-5, "reduced")
    res.save(tmp_path / "r.npz")
    res.save(tmp_path / "r.json")
    assert (tmp_path / "r.json").stat().st_size > 4 * (tmp_path / "r.npz").stat().st_size
    modal(rotor, n_modes=2).save(tmp_path / "m.json")  # and a JSON result of another module
    code = (
        "import sys, numpy as np; from symrotor.results import load; r = load(sys.argv[1]); "
        "print(type(r.history).__name__); np.save(sys.argv[2], r.displacement); print(repr(load(sys.argv[3])))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "r.npz"), str(tmp_path / "d.npy"), str(tmp_path / "m.json")],
        capture_output=True,
        text=True,
        check=True,
    )
    lines = out.stdout.strip().splitlines()
    assert lines[0] == "LowRank" and lines[1].startswith("ModalResult(speed=")  # its registry filled on load
    np.testing.assert_array_equal(np.load(tmp_path / "d.npy"), res.displacement)


def test_a_binary_result_with_a_pickled_array_is_refused(tmp_path, results):
    """An .npz whose array needs pickle (an object array) is refused in one line, as is one
    without its document."""
    results["modal"].save(tmp_path / "m.npz")
    with np.load(tmp_path / "m.npz") as z:
        parts = {k: z[k] for k in z.files}
    with open(tmp_path / "evil.npz", "wb") as fh:
        np.savez(fh, **parts, a999=np.array([print], dtype=object))
    with pytest.raises(InputError, match="not a symrotor result file"):
        Result.load(tmp_path / "evil.npz")
    with open(tmp_path / "nodoc.npz", "wb") as fh:
        np.savez(fh, x=np.zeros(3))
    with pytest.raises(InputError, match="without its symrotor document"):
        Result.load(tmp_path / "nodoc.npz")


def test_load_refuses_what_it_did_not_write(tmp_path, results):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"symrotor_result": "os.system", "format": 1, "data": {}}))
    with pytest.raises(InputError, match="not a symrotor result file"):
        Result.load(bad)
    results["modal"].save(tmp_path / "m.json")
    from symrotor.analysis.campbell import CampbellResult

    with pytest.raises(InputError, match="holds a ModalResult, not a CampbellResult"):
        CampbellResult.load(tmp_path / "m.json")


@pytest.mark.parametrize("name", ["modal", "campbell", "unbalance", "frf", "response"])
def test_rows_frames_and_plots(results, name, tmp_path):
    res = results[name]
    rows = res.rows()
    frame = res.to_frame()
    assert len(frame) == len(rows) and list(frame.columns) == list(rows[0])
    png = tmp_path / f"{name}.png"
    fig = res.plot(png)
    assert png.stat().st_size > 5000 and fig.axes
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_rows_carry_the_numbers(results):
    m = results["modal"]
    assert [r["frequency"] for r in m.rows()] == [x.frequency for x in m.modes]
    cb = results["campbell"]
    assert cb.to_frame().pivot(index="speed", columns="mode", values="frequency").to_numpy() == pytest.approx(
        cb.frequencies
    )


def test_undamped_natural_frequency_is_the_eigenvalue_modulus():
    rotor = load_rotor(UNB)
    res = modal(rotor, 2000.0, 6)
    lam = eigen(assemble_system(rotor), 2000.0, 6, left=False).lam
    lam = lam[lam.imag > 0]
    for m in res.modes:
        k = int(np.argmin(np.abs(lam.imag - m.frequency)))
        assert m.natural_frequency == pytest.approx(abs(lam[k]), rel=1e-12)
        assert m.natural_frequency > m.frequency  # damped: below the undamped frequency


def test_campbell_plot_draws_1x_and_2x_and_keeps_torsion_out_of_critical_speeds(results):
    import matplotlib.pyplot as plt

    fig = results["campbell"].plot()
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "1X" in labels and any(x.startswith("2X") for x in labels)
    assert fig.axes[1].get_ylabel().startswith("log decrement")  # the colour bar
    plt.close(fig)
    ss = load_rotor(EXAMPLES / "ex51_uniform_ss.toml")  # torsion held at one end: a torsional branch
    cb = campbell(ss, np.linspace(0, 20000, 21), 10)
    assert any(w == "torsional" for w in cb.whirl[0])
    assert all(c["whirl"] != "torsional" for c in cb.critical)


def _json(args, capsys) -> dict:
    assert main(args) == 0
    return json.loads(capsys.readouterr().out)


def test_units_rpm_in_and_out(capsys):
    rpm = np.pi / 30
    si = _json(["modal", str(NM), "--speed", str(20000 * rpm), "--modes", "4", "--json"], capsys)
    r = _json(["modal", str(NM), "--speed", "20000", "--modes", "4", "--units", "rpm", "--json"], capsys)
    assert r["units"] == "rpm" and r["speed"] == pytest.approx(20000)
    for a, b in zip(r["modes"], si["modes"], strict=True):
        assert a["frequency"] == pytest.approx(b["frequency"] / rpm, rel=1e-12)
        assert a["log_dec"] == b["log_dec"]
    cb = _json(["campbell", str(NM), "--speeds", "0:30000:4", "--modes", "3", "--units", "rpm", "--json"], capsys)
    ref = campbell(load_rotor(NM), np.linspace(0, 30000, 4) * rpm, 3)
    assert cb["speeds"] == pytest.approx([0, 10000, 20000, 30000])
    assert cb["modes"][0]["frequency"] == pytest.approx(ref.frequencies[:, 0] / rpm, rel=1e-12)
    un = _json(["unbalance", str(UNB), "--speeds", "5000:30000:40", "--units", "rpm", "--json"], capsys)
    assert all(5000 <= p["speed"] <= 30000 for p in un["peaks"]) and un["operating_speed"] == pytest.approx(2000 / rpm)


def test_every_plot_axis_names_its_unit(results, tmp_path):
    """Each axis label carries a unit in brackets ([-] for ratios), 3D mode shapes included."""
    import matplotlib.pyplot as plt

    figs = [results[k].plot() for k in ("modal", "campbell", "unbalance", "frf", "response")]
    figs += [results["modal"].figure(kind="3d"), results["unbalance"].figure("polar")]
    for fig in figs:
        for ax in fig.axes:
            labels = [ax.get_xlabel(), ax.get_ylabel()] + ([ax.get_zlabel()] if hasattr(ax, "get_zlabel") else [])
            for label in labels:
                assert not label or ("[" in label and "]" in label), (fig.axes[0].get_title(), label)
        plt.close(fig)


def test_static_and_sweep_results_plot(tmp_path):
    """Every result that has numbers along the rotor or over a grid draws them: the static
    deflection (in a length unit with short ticks) and a sweep's frequency change."""
    from symrotor.analysis.static import static
    from symrotor.detect.sweep import sweep

    rotor = load_rotor(NM)
    res = static(rotor, [(5, "v", 1000.0)])
    fig = res.plot(tmp_path / "static.png")
    assert (
        fig.axes[0].get_ylabel() in ("deflection [µm]", "deflection [mm]")
        and fig.axes[1].get_ylabel() == "slope [mrad]"
    )
    assert (tmp_path / "static.png").stat().st_size > 5000
    cant = load_rotor(EXAMPLES / "ex52_cantilever_uncracked.toml")
    sw = sweep(cant, [0.2, 0.5], [0.1, 0.3], 0.0, 2, progress=False, in_process=True)
    sw.plot(tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").stat().st_size > 5000
