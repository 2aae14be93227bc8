"""Stages of one long computation on stderr (`symrotor.progress`), shown for a large model."""

from __future__ import annotations

import subprocess
import sys
import threading

from symrotor.progress import reporting, stage
from tests.conftest import EXAMPLES


def test_the_stages_of_a_modal_analysis_are_shown_while_reported(example, capfd):
    from symrotor.analysis.modal import modal
    from symrotor.analysis.static import static
    from symrotor.assembly import assemble_system

    rotor = example("ex53_nelson_mcvaugh_cracked.toml")
    with reporting("modal"):
        modal(rotor, 2000.0, 4)
        assert "symrotor-progress" in [t.name for t in threading.enumerate()]  # the redraw thread
    err = capfd.readouterr().err
    assert "modal: assembling 18 elements" in err and "modal: Arnoldi, " in err
    with reporting("static"):
        static(rotor, [(13, "v", 1.0)])
    free = len(assemble_system(rotor).free)  # less the twist held as the reference: free in torsion
    assert f"static: solving K u = F ({free - 1} DOFs)" in capfd.readouterr().err
    assert "symrotor-progress" not in [t.name for t in threading.enumerate()]  # ended with the report
    stage("outside any report")  # costs nothing and shows nothing
    modal(rotor, 2000.0, 4)
    assert capfd.readouterr().err == ""


def test_the_command_line_shows_stages_for_a_large_rotor_only(tmp_path):
    text = (EXAMPLES / "ex51_uniform_ss.toml").read_text()
    big = tmp_path / "big.toml"
    big.write_text(text.replace("n_elements = 6", "n_elements = 20000"))
    run = lambda path: subprocess.run(  # noqa: E731
        [sys.executable, "-m", "symrotor.cli", "modal", str(path), "--modes", "2"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    large, small = run(big), run(EXAMPLES / "ex51_uniform_ss.toml")
    assert large.returncode == 0 and small.returncode == 0, large.stderr + small.stderr
    assert "modal: assembling 20000 elements" in large.stderr and "residual check" in large.stderr
    assert small.stderr == ""
    assert large.stdout.splitlines()[0] == small.stdout.splitlines()[0]  # the same report on stdout
