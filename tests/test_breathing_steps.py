"""Response-driven breathing stepped with its switchings located (symrotor/transient/
breathing_steps.py) and compiled (symrotor/_native/gl_steps.c): the bilinear oscillator's
closed form, order 4 through the switchings, and the compiled steps equal to the numpy ones."""

from __future__ import annotations

import numpy as np
import pytest

from symrotor.laws import breathing
from symrotor.model import Rotor
from symrotor.transient import breathing_steps, integrate, native_steps
from symrotor.transient.speed import SpeedProfile
from symrotor.transient.varying_system import FIXED, N_SAMPLES, CrackTerm, PartsLayout, TimeVarying

MASS, K_OPEN, K_CLOSED = 2.0, 800.0, 3200.0  # kg, N/m: w1 = 20 rad/s open, w2 = 40 rad/s closed


def bilinear_oscillator() -> TimeVarying:
    """m y'' + k(y) y = 0 as a one-coordinate cracked system: the crack (a switch at angle 0
    whose curvature is y itself) open while y > 0, stiffness K_OPEN, else K_CLOSED."""
    layout = PartsLayout()
    fixed = {"M_u": MASS, "K_u": K_CLOSED}
    for name in FIXED:
        layout.add(name, [[[fixed.get(name, 0.0)]]])
    series = {}
    for name in ("dM", "dG", "dK", "dGst"):
        runs = np.zeros((N_SAMPLES, 1, 1))
        if name == "dK":
            runs[0, 0, 0] = K_OPEN - K_CLOSED  # the constant term of the angle series
        series[name] = layout.add(f"crack0.{name}", runs)
    crack = CrackTerm(breathing.law("switch"), False, 0.0, np.array([-1, 0, -1, -1]), series)
    return TimeVarying(None, SpeedProfile.constant(0.0), layout.array(), (crack,))


def bilinear_exact(t: np.ndarray, amplitude: float) -> np.ndarray:
    """y(t) from y(0) = amplitude > 0 at rest: A cos(w1 t) while open, then a closed half-wave
    of amplitude A w1 / w2 and period pi / w2, repeating with period pi / w1 + pi / w2."""
    w1, w2 = np.sqrt(K_OPEN / MASS), np.sqrt(K_CLOSED / MASS)
    period = np.pi / w1 + np.pi / w2
    q = np.mod(t + 0.5 * np.pi / w1, period)  # time since an upward zero crossing
    open_ = q < np.pi / w1
    return np.where(open_, amplitude * np.sin(w1 * q), -amplitude * w1 / w2 * np.sin(w2 * (q - np.pi / w1)))


def _run(h_per_sample: int, t: np.ndarray) -> np.ndarray:
    tv = bilinear_oscillator()
    force = lambda times: np.zeros((len(times), 1))  # noqa: E731
    return integrate.run_steps(tv, force, t, np.array([1e-3, 0.0]), float(t[1] - t[0]) / h_per_sample)[:, 0]


def test_the_bilinear_oscillator_switches_where_its_closed_form_does():
    """Over 6 periods (12 switchings), with the switching instants located in the step: the
    error against the closed form falls at order 4 (16x per halving, not the 2x of switching at
    the steps' starts), below 2e-6 of the amplitude at h w = 0.035 (measured 2.3e-8)."""
    t = np.linspace(0.0, 6 * (np.pi / 20 + np.pi / 40), 801)
    exact = bilinear_exact(t, 1e-3)
    errors = [np.abs(_run(m, t) - exact).max() / 1e-3 for m in (1, 2)]
    assert errors[1] < 2e-6, errors
    assert errors[0] / errors[1] > 10, errors


def _switching_rotor(law: str) -> Rotor:
    from symrotor.verify import ss_shaft

    d = ss_shaft(6).to_dict()
    d["gravity"] = [-9.81, 0.0]
    d["crack"] = [{"x": 0.3, "depth": 0.3, "model": law, "frame": "rotating"}]
    d["speed"] = 200.0
    d["bearing"] = [{"node": n, "kyy": 2e7, "kzz": 2e7, "cyy": 2e3, "czz": 2e3} for n in (1, 7)]
    d["support"] = [{"node": 1, "dofs": ["phi"]}]
    d["disk"] = [{"node": 4, "mass": 2.0, "Ip": 0.0, "Id": 0.0, "unbalance": 1e-5}]
    return Rotor.from_dict(d)


@pytest.mark.parametrize("law", ["switch", "moment"])
def test_compiled_breathing_steps_equal_the_numpy_steps(law, monkeypatch):
    """The C stepper's response-driven breathing (the law at every step, a switching handed
    back to be located) takes the same steps as the numpy loop, full order and on a basis."""
    from symrotor.transient.forcing import build_forcing
    from symrotor.transient.solve import free_start
    from symrotor.transient.varying_basis import Ladder
    from symrotor.transient.varying_system import time_varying

    if not native_steps.available():
        pytest.skip("no C compiler")
    rotor = _switching_rotor(law)
    tv = time_varying(rotor, 200.0)
    forcing = build_forcing(tv.system, [], rotor, "static")
    free = tv.system.free
    x0 = free_start(tv.system, forcing)
    t = np.linspace(0.0, 0.06, 61)  # two turns: four switchings
    T = Ladder.of(tv, forcing, x0).basis(6).T
    for sys_, B in ((tv, None), (tv.projected(T), T)):
        D = np.eye(len(free)) if B is None else B
        force = lambda times, D=D: forcing.at(times)[:, free] @ D  # noqa: E731
        y0 = x0 if B is None else np.concatenate([np.linalg.lstsq(B, x0[: len(free)])[0], np.zeros(B.shape[1])])
        runs = []
        for compiled in (True, False):
            monkeypatch.setattr(native_steps, "breathing_available", lambda tv, n, c=compiled: c)
            runs.append(breathing_steps.breathing_run(sys_, force, t, y0, 4, B))
        scale = np.abs(runs[1] - runs[1][0]).max()
        np.testing.assert_allclose(runs[0], runs[1], rtol=0, atol=1e-9 * scale)
