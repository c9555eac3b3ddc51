"""The run figure: the true walls drawn where asked, legend entries named by the matched wall
label with the intersection curve among them, the environment in the title, few ticks."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.image
import matplotlib.pyplot as plt
import numpy as np
import pytest

from tactile_opt.plotting import draw_run, plot_runs, primitive_label


def _drawn(env, record, **kw):
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    draw_run(ax, env, record, **kw)
    return fig, ax


def test_legend_names_matched_labels_and_the_intersection(lab_run) -> None:
    env, record = lab_run
    fig, ax = _drawn(env, record)
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    plt.close(fig)
    labels = sorted(p.matched_label for p in record.primitives)
    assert labels == ["lateral_bore", "main_bore"]
    for label in labels:
        assert any(t.startswith(f"{label}: cylinder r ") and "(true " in t for t in texts), texts
        assert f"true wall {label}" in texts
    assert any(t.startswith("intersection ") and "∩" in t for t in texts), texts
    assert not any("#" in t for t in texts)  # no "cylinder #0"
    assert env.name in ax.get_title()


def test_truth_toggle(lab_run) -> None:
    env, record = lab_run
    counts = {}
    for truth in (True, False):
        fig, ax = _drawn(env, record, truth=truth)
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        counts[truth] = sum(len(c.get_offsets()) for c in ax.collections
                            if hasattr(c, "get_offsets"))  # fmt: skip
        assert any(t.startswith("true wall") for t in texts) is truth
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):  # clean ticks: a handful per axis
            lo, hi = sorted(axis.get_view_interval())
            ticks = [v for v in axis.get_major_locator()() if lo <= v <= hi]
            assert 2 <= len(ticks) <= 8
        plt.close(fig)
    assert counts[True] > counts[False] + 1000  # thousands of wall points, visible


def test_primitive_label_units(lab_run) -> None:
    env, record = lab_run
    p = record.primitives[0]
    text = primitive_label(p, env.ground_truth[p.matched_label])
    r = 100 * p.dimensions["radius"]
    true = 100 * env.ground_truth[p.matched_label].dimensions()["radius"]
    assert text == f"{p.matched_label}: cylinder r {r:.2f} cm (true {true:.2f}), " \
                   f"{p.n_points} touches"  # fmt: skip


@pytest.mark.parametrize("truth", [True, False])
def test_plot_runs_writes_a_picture(lab_run, tmp_path: Path, truth: bool) -> None:
    env, record = lab_run
    out = plot_runs(env, [record, record], tmp_path / "fig" / "run.png", truth=truth)
    img = matplotlib.image.imread(out)[..., :3]
    assert img.shape[1] > img.shape[0]  # two panels side by side
    assert (img.min(axis=-1) < 0.9).mean() > 0.05  # not blank
    assert sorted(p.name for p in out.parent.iterdir()) == ["run.png"]  # written atomically
    assert np.isfinite(img).all()
