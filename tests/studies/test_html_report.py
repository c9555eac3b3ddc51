"""``tactile-opt report --html``: every study in the store on one self-contained page, with its
table and charts, checked in a real headless browser."""

from __future__ import annotations

from pathlib import Path

import pytest
from browser_pages import browser, colour_pixels
from report_store import fill_report_store
from studies_helpers import tiny_config

from tactile_opt.cli import main
from tactile_opt.plotting.html import PALETTE
from tactile_opt.studies import ResultStore, plan


@pytest.fixture(scope="module")
def chromium():
    with browser() as b:
        yield b


def _store(path: Path) -> list[str]:
    with ResultStore(path) as store:
        fill_report_store(store, beyond=True)
        for case in plan(tiny_config("mine"), check=False):  # a user's sweep
            store.put(case, status="done", metrics={"touches": 7, "path_length_m": 2.0,
                                                    "motion_time_s": 5.0, "identified": False})
        return store.studies()


def test_report_prints_markdown_without_html(tmp_path: Path, capsys) -> None:
    _store(tmp_path / "s.sqlite")
    assert main(["report", "--store", str(tmp_path / "s.sqlite")]) == 0
    out = capsys.readouterr().out
    assert out.startswith("# Study results") and "## Study mine" in out and "## Table I" in out
    assert main(["report", "--store", str(tmp_path / "none.sqlite")]) == 2
    assert "no results store" in capsys.readouterr().err


def test_report_html_renders_every_study(chromium, tmp_path: Path, capsys) -> None:
    studies = _store(tmp_path / "s.sqlite")
    out = tmp_path / "results" / "report.html"
    assert main(["report", "--store", str(tmp_path / "s.sqlite"), "--html", str(out)]) == 0
    assert f"report written to {out}" in capsys.readouterr().out
    page = chromium.open(out)
    assert page.errors == [] and page.requests == []
    sections = page.page.evaluate("() => Array.from(document.querySelectorAll('section'))"
                                  ".map(s => s.id)")  # fmt: skip
    assert sorted(sections) == sorted(studies) and len(studies) == 8
    traces = page.traces()
    assert len(traces) == 2 * len(studies)  # two charts per study
    assert all(n >= 1 for n in traces.values())
    tables = page.page.evaluate("() => document.querySelectorAll('section table').length")
    assert tables == len(studies)
    text = page.page.inner_text("#mine")
    assert "lab_tank" in text and "0/2 (0 %" in text
    image = page.screenshot("#fig5")
    assert colour_pixels(image, PALETTE[0]) > 500 and colour_pixels(image, PALETTE[1]) > 500


def test_an_empty_store_gives_a_page_that_says_so(tmp_path: Path) -> None:
    from tactile_opt.studies.html_report import write_html_report

    out = write_html_report(tmp_path / "empty.sqlite", tmp_path / "r.html")
    assert "No study results in the store." in out.read_text(encoding="utf-8")
