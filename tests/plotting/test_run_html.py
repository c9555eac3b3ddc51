"""``tactile-opt explore --html``: one self-contained page with the 3-D scene of the run and a
slider that replays it, checked in a real headless browser."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from browser_pages import browser, colour_pixels

from tactile_opt.cli import main
from tactile_opt.plotting import run_html
from tactile_opt.plotting.html import PALETTE


@pytest.fixture(scope="module")
def chromium():
    with browser() as b:
        yield b


def test_scene_traces_and_replay_data(lab_run) -> None:
    env, record = lab_run
    fig, replay = run_html.run_figure(env, record)
    names = [t.name for t in fig.data]
    walls = [n for n in names if n.startswith("true wall")]
    assert sorted(walls) == ["true wall lateral_bore", "true wall main_bore"]
    assert sum(n.startswith("fit ") for n in names) == len(record.primitives)
    assert sum(n.startswith("intersection ") for n in names) == 1
    assert names[replay["path"]["trace"]].startswith("tip path")
    groups = replay["groups"]
    assert sorted(i for g in groups for i in g["idx"]) == list(range(record.n_touches))
    assert [names[g["trace"]].split(":")[0] for g in groups] == [
        p.matched_label for p in record.primitives
    ]
    cut = replay["cut"]
    assert len(cut) == record.n_touches + 1 and cut[-1] == len(record.path)
    assert cut[0] == 1 and all(a <= b for a, b in itertools.pairwise(cut))
    no_truth, _ = run_html.run_figure(env, record, truth=False)
    assert len(no_truth.data) == len(fig.data) - 2


def test_touches_are_found_on_the_path(lab_run) -> None:
    _, record = lab_run
    at = run_html.touch_path_indices(record)
    assert np.all(np.diff(at) >= 0)
    gap = np.linalg.norm(record.path[at] - record.true_points, axis=1)
    assert gap.max() < 1e-6  # the path passes through each true contact point


@pytest.mark.slow
def test_explore_html_opens_in_a_browser(chromium, tmp_path: Path, monkeypatch, capsys) -> None:
    seen = {}
    real = run_html.run_page

    def spy(env, record, path, **kw):
        seen.update(env=env, record=record, kw=kw)
        return real(env, record, path, **kw)

    monkeypatch.setattr(run_html, "run_page", spy)
    out = tmp_path / "out" / "run.html"
    assert main(["explore", "--env", "junction", "--html", str(out)]) == 0
    assert f"interactive page written to {out}" in capsys.readouterr().out
    text = out.read_text(encoding="utf-8")
    assert "<script src=" not in text and "cdn." not in text.split("</script>", 1)[1]
    fig, replay = run_html.run_figure(seen["env"], seen["record"], **seen["kw"])
    record = seen["record"]

    page = chromium.open(out)
    assert page.errors == [] and page.requests == []
    assert page.traces() == {run_html.SCENE_ID: len(fig.data)}
    image = page.screenshot(f"#{run_html.SCENE_ID}")
    assert image.std() > 0.05  # not blank
    for k in range(len(record.primitives)):  # the touches (and walls) of each primitive drawn
        assert colour_pixels(image, PALETTE[k]) > 50, k

    # replay: the slider at 5 shows five touches and the path up to the fifth
    move = "el => { el.value = 5; el.dispatchEvent(new Event('input')); }"
    page.page.eval_on_selector(f"#{run_html.SCENE_ID}-slider", move)
    lengths = page.page.evaluate(
        f"() => document.getElementById('{run_html.SCENE_ID}').data.map(t => t.x.length)"
    )
    assert lengths[replay["path"]["trace"]] == replay["cut"][5]
    assert sum(lengths[g["trace"]] for g in replay["groups"]) == 5
    label = page.page.inner_text(f"#{run_html.SCENE_ID}-label")
    assert label == f"touches shown: 5 / {record.n_touches}"
    assert page.errors == []
