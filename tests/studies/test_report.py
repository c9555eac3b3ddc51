"""Study numbers and figures from the store only."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from tactile_opt.errors import InvalidInputError
from tactile_opt.studies import (
    ResultStore,
    StudyConfig,
    make_figures,
    plan,
    report,
    wilson_interval,
)


@pytest.mark.parametrize(
    ("k", "n", "lo", "hi"),
    [(9, 10, 0.5958, 0.9821), (0, 20, 0.0, 0.1611), (20, 20, 0.8389, 1.0), (5, 10, 0.2366, 0.7634)],
)
def test_wilson_interval_matches_reference_values(k: int, n: int, lo: float, hi: float) -> None:
    got = wilson_interval(k, n)
    assert got == pytest.approx((lo, hi), abs=1e-4)
    assert got[0] <= k / n <= got[1]


def test_wilson_interval_edges() -> None:
    assert all(math.isnan(v) for v in wilson_interval(0, 0))
    with pytest.raises(InvalidInputError, match="0 <= successes <= n"):
        wilson_interval(3, 2)


def _fill(store: ResultStore, *, beyond: bool = False) -> None:
    """Fake stored results of the four paper studies (two trials each), and with ``beyond``
    of the three ``beyond_*`` ones."""
    configs = {
        "fig5": StudyConfig(name="fig5", environments=("junction", "generic"),
                            strategies=("usd", "best-cone"), trials=2),
        "irregular": StudyConfig(name="irregular", environments=("junction",),
                                 strategies=("best-cone",), irregularities=(0.001, 0.02), trials=2),
        "eccentricity": StudyConfig(name="eccentricity", environments=("generic",),
                                    strategies=("best-cone",), eccentricities=(0.0, 0.5), trials=2),
        "table1": StudyConfig(name="table1", environments=("lab_tank",),
                              strategies=("usd", "best-cone"), tolerance=0.02, trials=2),
    }  # fmt: skip
    if beyond:
        configs.update({
            "beyond_fig5": StudyConfig(name="beyond_fig5", environments=("junction",),
                                       strategies=("best-cone", "info-gain"), trials=2),
            "beyond_irregular": StudyConfig(name="beyond_irregular", environments=("junction",),
                                            strategies=("best-cone", "gpis"),
                                            irregularities=(0.001, 0.01), trials=2),
            "beyond_table1": StudyConfig(name="beyond_table1", environments=("lab_tank",),
                                         strategies=("info-gain",), tolerance=0.02, trials=2),
        })  # fmt: skip
    for config in configs.values():
        for case in plan(config, check=False):
            ok = case.trial == 0
            metrics = {
                "touches": 10 + case.trial, "path_length_m": 1.0 + case.trial,
                "motion_time_s": 40.0, "identified": ok, "cylinder_identified": ok,
            }  # fmt: skip
            store.put(case, status="done", metrics=metrics)


def test_summaries_and_tables(tmp_path: Path) -> None:
    with ResultStore(tmp_path / "r.sqlite") as store:
        _fill(store)
        fig5 = report.fig5_summary(store)
        assert len(fig5) == 4
        g = fig5[0]
        assert g["n"] == 2 and g["path_length_m_mean"] == 1.5
        assert g["path_length_m_sd"] == pytest.approx(math.sqrt(0.5))
        assert g["rate"] == 0.5 and g["touches_mean_ok"] == 10.0
        ecc = report.eccentricity_summary(store)
        assert [e["eccentricity"] for e in ecc] == [0.0, 0.5]
        text = report.report_markdown(store)
    assert "## Table I" in text and "| usd | 10.5 ± 0.7 | 68 |" in text
    assert "1/2 (50 %" in text and "| 0.5 | best-cone |" in text


def test_make_figures_writes_every_output(tmp_path: Path) -> None:
    with ResultStore(tmp_path / "r.sqlite") as store:
        _fill(store)
    written = make_figures(tmp_path / "r.sqlite", tmp_path / "figures")
    names = sorted(p.name for p in written)
    assert names == sorted([
        "fig5_path_length.png", "fig5_touches.png", "irregular_convergence.png",
        "irregular_touches.png", "eccentricity.png", "table1.md", "results.md",
    ])  # fmt: skip
    assert all(p.stat().st_size > 0 for p in written)
    assert (tmp_path / "figures" / "table1.md").read_text().startswith("## Table I")


def test_beyond_studies_get_their_own_tables_and_figures(tmp_path: Path) -> None:
    with ResultStore(tmp_path / "r.sqlite") as store:
        _fill(store, beyond=True)
        text = report.report_markdown(store)
    assert "## Beyond the paper: Figure 5" in text and "| junction | info-gain |" in text
    assert "| 1 % | gpis |" in text and "| info-gain | 10.5 ± 0.7 | – |" in text
    written = make_figures(tmp_path / "r.sqlite", tmp_path / "figures")
    names = {p.name for p in written}
    assert {"beyond_fig5_path_length.png", "beyond_fig5_touches.png",
            "beyond_irregular_convergence.png", "beyond_irregular_touches.png",
            "beyond_table1.md", "fig5_path_length.png"} <= names  # fmt: skip
    assert (tmp_path / "figures" / "beyond_table1.md").read_text().startswith("## Beyond")


def test_empty_store_gives_an_empty_report(tmp_path: Path) -> None:
    written = make_figures(tmp_path / "empty.sqlite", tmp_path / "out")
    assert [p.name for p in written] == ["results.md"]
    assert "No study results" in written[0].read_text()


def test_write_keeping_notes_keeps_what_followed_the_mark(tmp_path) -> None:
    from tactile_opt.errors import InvalidInputError
    from tactile_opt.studies.report import write_keeping_notes

    mark = "<!-- end -->"
    out = tmp_path / "r.md"
    write_keeping_notes(out, f"table 1\n{mark}", mark)
    assert out.read_text() == f"table 1\n{mark}\n"
    out.write_text(out.read_text() + "\n\nhand-written notes\n")
    write_keeping_notes(out, f"table 2\n{mark}\n", mark)
    assert out.read_text() == f"table 2\n{mark}\nhand-written notes\n"
    with pytest.raises(InvalidInputError, match="mark"):
        write_keeping_notes(out, "no mark here", mark)
