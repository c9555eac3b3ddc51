"""Study numbers and figures from the store only."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from report_store import fill_report_store

from tactile_opt.errors import InvalidInputError
from tactile_opt.studies import ResultStore, make_figures, report, wilson_interval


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


def test_summaries_and_tables(tmp_path: Path) -> None:
    with ResultStore(tmp_path / "r.sqlite") as store:
        fill_report_store(store)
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
        fill_report_store(store)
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
        fill_report_store(store, beyond=True)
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


@settings(max_examples=200)
@given(st.integers(0, 400).flatmap(lambda n: st.tuples(st.integers(0, n), st.just(n))),
       st.floats(0.5, 3.5))  # fmt: skip
def test_wilson_interval_is_the_closed_form(kn: tuple[int, int], z: float) -> None:
    """scipy's interval agrees with the score-interval formula (the hand-written one it
    replaced) to rounding, at any level."""
    k, n = kn
    if n == 0:
        assert all(math.isnan(v) for v in wilson_interval(k, n, z))
        return
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    lo, hi = wilson_interval(k, n, z)
    assert lo == pytest.approx(max(0.0, centre - half), abs=1e-12)
    assert hi == pytest.approx(min(1.0, centre + half), abs=1e-12)


PAPER_RESULTS = Path(__file__).resolve().parents[2] / "paper" / "figures" / "results.md"


def test_a_store_with_one_study_keeps_the_other_sections(tmp_path: Path) -> None:
    """Drawing from a store that holds fig5 alone rebuilds fig5's section of the existing
    results.md and keeps every other section byte for byte (the paper's report lost 71 lines
    this way)."""
    out = tmp_path / "figures"
    out.mkdir()
    old = PAPER_RESULTS.read_text(encoding="utf-8")
    (out / "results.md").write_text(old, encoding="utf-8")
    with ResultStore(tmp_path / "r.sqlite") as store:
        fill_report_store(store, only=("fig5",))
        assert store.studies() == ["fig5"]
        make_figures(store, out)
    new = (out / "results.md").read_text(encoding="utf-8")
    old_sections, new_sections = report._sections(old), report._sections(new)
    assert list(new_sections) == list(old_sections)
    fig5 = report.SECTIONS["fig5"][0]
    assert new_sections[fig5] != old_sections[fig5] and "| generic | usd |" in new_sections[fig5]
    for title, text in old_sections.items():
        if title != fig5:
            assert new_sections[title] == text
    assert len(new.splitlines()) >= len(old.splitlines()) - 8  # fig5's table may shrink


def test_merge_keeps_unknown_sections_and_notes_and_rebuilds_a_users_study(
    tmp_path: Path,
) -> None:
    from studies_helpers import tiny_config

    from tactile_opt.studies import plan

    previous = ("# Study results\n\nNotes of ours.\n\n## Hand-written\n\nkeep me\n\n"
                "## Study tiny\n\nstale\n")  # fmt: skip
    with ResultStore(tmp_path / "r.sqlite") as store:
        for case in plan(tiny_config(), check=False):
            metrics = {"touches": 5, "path_length_m": 1.0, "motion_time_s": 9.0,
                       "identified": True}  # fmt: skip
            store.put(case, status="done", metrics=metrics)
        text = report.merge_report(store, previous)
    assert text.startswith("# Study results\n\nNotes of ours.\n\n## Study tiny\n")
    assert "stale" not in text and "| lab_tank | usd | 1 | 0 % | 0 | 5.0 ± 0.0 |" in text
    assert text.endswith("## Hand-written\n\nkeep me\n")


def test_figures_folder_names() -> None:
    from tactile_opt.studies.figures import figures_folder

    assert figures_folder("results") == Path("results/figures")
    assert figures_folder("paper") == Path("paper/figures")
    assert figures_folder("/tmp/x") == Path("/tmp/x")
    assert figures_folder(Path("paper/figures")) == Path("paper/figures")
