"""Stages of one long computation on stderr (`symrotor.progress`), shown for a large model."""

from __future__ import annotations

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


def test_the_command_line_shows_stages_for_a_large_rotor_only(tmp_path, capfd, monkeypatch):
    """At PROGRESS_ELEMENTS elements and above the command shows its stages on stderr, below it
    shows nothing; stdout is the same report (the threshold lowered to 2000 here: the 20 000
    of the release cost 3.5 s in two processes)."""
    import symrotor.cli.common as common
    from symrotor.cli import main

    monkeypatch.setattr(common, "PROGRESS_ELEMENTS", 2000)
    text = (EXAMPLES / "ex51_uniform_ss.toml").read_text()
    big = tmp_path / "big.toml"
    big.write_text(text.replace("n_elements = 6", "n_elements = 2000"))
    runs = []
    for path in (big, EXAMPLES / "ex51_uniform_ss.toml"):
        assert main(["modal", str(path), "--modes", "2"]) == 0
        runs.append(capfd.readouterr())
    large, small = runs
    assert "modal: assembling 2000 elements" in large.err and "residual check" in large.err, large.err
    assert small.err == ""
    assert large.out.splitlines()[0] == small.out.splitlines()[0]  # the same report on stdout
