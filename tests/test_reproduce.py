"""`symrotor reproduce`: the reduced model against the exact solution on the paper's figures,
and the efficiency rows (full stepping at matched accuracy)."""

from __future__ import annotations

import pytest

from symrotor.paths import examples_dir
from symrotor.reproduce import cases, reproduce, run_case

# two time-invariant figures, one of each kind of load (the others, and every figure's 2 %
# bar, in the slow test_every_figure)
CHEAP = (1, 10)


@pytest.mark.parametrize("fig", CHEAP)
def test_reduced_within_two_percent_and_cheaper_than_stepping(fig, tmp_path):
    case = next(c for c in cases() if c.fig == fig)
    row = run_case(case, examples_dir(), tmp_path)
    assert row["l2"] < 0.02  # the quality bar: reduced vs exact below 2 % in every figure
    assert row["l2_stepping"] <= max(row["l2"], case.tol) * 1.0000001
    assert row["stepping_substeps"] >= 1 and (tmp_path / row["png"]).stat().st_size > 10_000


@pytest.mark.slow
def test_every_figure(tmp_path):
    rows = reproduce(tmp_path, progress=False)
    by_fig = {r["fig"]: r for r in rows}
    assert set(by_fig) == set(range(1, 12))
    for r in rows:
        if "l2" in r:  # Fig. 6 included: its reduced run is the full model (docs/reduction.md)
            assert r["l2"] < 0.02, r
    assert (tmp_path / "report.md").read_text().count("| ") > 20
