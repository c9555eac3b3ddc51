"""Every study figure and table, drawn from the results store only (``tactile-opt figures``).

Writes, for each paper study present in the store: ``fig5_path_length.png`` and
``fig5_touches.png`` (bars, mean ± sd per strategy and environment), ``irregular_convergence.png``
and ``irregular_touches.png``, ``eccentricity.png`` (rates with 95 % Wilson bands),
``table1.md``, and ``results.md`` with every table; for our ``beyond_*`` studies
``beyond_fig5_path_length.png``, ``beyond_fig5_touches.png``,
``beyond_irregular_convergence.png``, ``beyond_irregular_touches.png`` and ``beyond_table1.md``;
for the sweeps on the MuJoCo arm ``irregular_arm_convergence.png``, ``irregular_arm_touches.png``
and ``eccentricity_arm.png``.

Every file is written atomically (:mod:`tactile_opt._io`). ``results.md`` is merged with the one
already in the folder: the sections of studies the store holds are rebuilt, the others are kept
as they were, so drawing from a store with one study never deletes the tables of the rest. The
default folder is ``results/figures/`` (ignored by git); ``paper/figures/``, the tracked
reproduction, is written only when asked for (:func:`figures_folder`).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from tactile_opt._io import write_text
from tactile_opt.studies import report
from tactile_opt.studies.store import ResultStore

__all__ = ["DESTINATIONS", "figures_folder", "make_figure8", "make_figures"]

#: Named figure folders: ``results`` (the default, ignored by git) and ``paper`` (the tracked
#: reproduction report); any other value of ``--out`` is a folder path.
DESTINATIONS: dict[str, Path] = {"results": Path("results/figures"), "paper": Path("paper/figures")}

logger = logging.getLogger(__name__)


def _fig5(store: ResultStore, out: Path, study: str = "fig5") -> list[Path]:
    from tactile_opt.plotting import plot_grouped_bars

    groups = report.fig5_summary(store, study)
    envs = list(dict.fromkeys(g["env"] for g in groups))
    strategies = list(dict.fromkeys(g["strategy"] for g in groups))
    by = {(g["env"], g["strategy"]): g for g in groups}
    written = []
    for metric, label, name in (
        ("path_length_m", "end-effector path length [m]", f"{study}_path_length.png"),
        ("touches", "touches", f"{study}_touches.png"),
    ):
        m = np.full((len(envs), len(strategies)), np.nan)
        s = np.full_like(m, np.nan)
        for i, e in enumerate(envs):
            for j, st in enumerate(strategies):
                g = by.get((e, st))
                if g is not None:
                    m[i, j], s[i, j] = g[f"{metric}_mean"], g[f"{metric}_sd"]
        written.append(
            plot_grouped_bars(envs, strategies, m, s, out / name, ylabel=label,
                              title="Mean ± sd over trials (Figure 5)" if study == "fig5"
                              else "Mean ± sd over trials (Figure 5's setting)")
        )  # fmt: skip
    return written


def _irregular(store: ResultStore, out: Path, study: str = "irregular") -> list[Path]:
    from tactile_opt.plotting import plot_mean_band, plot_rate_band

    groups = report.irregular_summary(store, study)
    title = "Best Cone on irregular walls" + (" (MuJoCo arm)" if study.endswith("_arm") else "")
    x = [100 * g["irregularity"] for g in groups]
    paper_touches = {100 * k: v for k, v in report.PAPER["irregular_touches"].items()}
    return [
        plot_rate_band(
            x, [g["rate"] for g in groups], [g["rate_lo"] for g in groups],
            [g["rate_hi"] for g in groups], out / f"{study}_convergence.png",
            xlabel="wall irregularity σ [% of radius]", ylabel="convergence rate",
            title=title,
        ),
        plot_mean_band(
            x, [g["touches_mean_ok"] for g in groups], [g["touches_sd_ok"] for g in groups],
            out / f"{study}_touches.png", xlabel="wall irregularity σ [% of radius]",
            ylabel="touches to identify (converged runs)", title=title,
            reference=paper_touches,
        ),
    ]  # fmt: skip


def _eccentricity(store: ResultStore, out: Path, study: str = "eccentricity") -> list[Path]:
    from tactile_opt.plotting import plot_rate_band

    groups = report.eccentricity_summary(store, study)
    arm = " (MuJoCo arm)" if study.endswith("_arm") else ""
    return [
        plot_rate_band(
            [g["eccentricity"] for g in groups], [g["rate"] for g in groups],
            [g["rate_lo"] for g in groups], [g["rate_hi"] for g in groups],
            out / f"{study}.png", xlabel="eccentricity of the body",
            ylabel="fraction identified as a cylinder", title=f"Elliptic bore (generic shape){arm}",
            reference=report.PAPER["eccentricity_rate"],
        )
    ]  # fmt: skip


def _table1(store: ResultStore, out: Path, study: str = "table1") -> list[Path]:
    return [write_text(out / f"{study}.md", report.study_markdown(store, study))]


def _beyond_irregular(store: ResultStore, out: Path) -> list[Path]:
    """Convergence rate and touches per irregularity level, one bar per strategy."""
    from tactile_opt.plotting import plot_grouped_bars

    groups = report.irregular_summary(store, "beyond_irregular")
    levels = sorted({g["irregularity"] for g in groups})
    strategies = list(dict.fromkeys(g["strategy"] for g in groups))
    by = {(g["irregularity"], g["strategy"]): g for g in groups}
    names = [f"{100 * v:g} %" for v in levels]
    written = []
    for key, sd_key, label, name in (
        ("rate", None, "convergence rate", "beyond_irregular_convergence.png"),
        ("touches_mean_ok", "touches_sd_ok", "touches (converged runs)",
         "beyond_irregular_touches.png"),
    ):  # fmt: skip
        m = np.full((len(levels), len(strategies)), np.nan)
        s = np.zeros_like(m)
        for i, v in enumerate(levels):
            for j, st in enumerate(strategies):
                g = by.get((v, st))
                if g is not None:
                    m[i, j] = g[key]
                    s[i, j] = g[sd_key] if sd_key else 0.0
        written.append(
            plot_grouped_bars(names, strategies, m, s, out / name, ylabel=label,
                              title="Irregular junction walls (σ in % of the radius)")
        )  # fmt: skip
    return written


_MAKERS = {
    "fig5": _fig5,
    "irregular": _irregular,
    "eccentricity": _eccentricity,
    "table1": _table1,
    "beyond_fig5": lambda db, out: _fig5(db, out, "beyond_fig5"),
    "beyond_irregular": _beyond_irregular,
    "beyond_table1": lambda db, out: _table1(db, out, "beyond_table1"),
    "irregular_arm": lambda db, out: _irregular(db, out, "irregular_arm"),
    "eccentricity_arm": lambda db, out: _eccentricity(db, out, "eccentricity_arm"),
}


def make_figure8(out: str | Path, *, truth: bool = True) -> Path:
    """Figure 8 of the paper: a USD and a Best Cone run in the laboratory junction, side by
    side (two seeded runs of ``explore``, seed 1, 2 % tolerance as in Table I), written to
    ``out/fig8_usd_vs_best_cone.png``; returns the path."""
    from tactile_opt.environments import lab_tank
    from tactile_opt.exploration import explore
    from tactile_opt.plotting import plot_runs

    env = lab_tank()
    runs = [explore(env, name, seed=1, tolerance=0.02) for name in ("usd", "best-cone")]
    return plot_runs(env, runs, Path(out) / "fig8_usd_vs_best_cone.png", seed=1, truth=truth)


def figures_folder(out: str | Path) -> Path:
    """The folder that ``--out`` names: ``"results"`` → ``results/figures``, ``"paper"`` →
    ``paper/figures`` (relative to the working directory, like the default store); anything
    else is the folder itself.

    >>> figures_folder("paper").as_posix(), figures_folder("/tmp/figs").as_posix()
    ('paper/figures', '/tmp/figs')
    """
    return DESTINATIONS.get(str(out), Path(out))


def make_figures(store: ResultStore | str | Path, out: str | Path) -> list[Path]:
    """Draw every figure and table the store has results for; returns the files written.

    Parameters
    ----------
    store : ResultStore or path
        The results store (read only).
    out : str or Path
        Output folder (created). The sections of ``out/results.md`` of studies the store does
        not hold are kept (:func:`~tactile_opt.studies.report.merge_report`).
    """
    owned = not isinstance(store, ResultStore)
    db = ResultStore(store) if owned else store
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    try:
        present = set(db.studies())
        written: list[Path] = []
        for name, maker in _MAKERS.items():
            if name not in present:
                logger.info("no results of study %r in %s: skipped", name, db.path)
                continue
            if db.count(name, "done") == 0:
                logger.warning("study %r has no finished case: skipped", name)
                continue
            written.extend(maker(db, folder))
        results = folder / "results.md"
        previous = results.read_text(encoding="utf-8") if results.is_file() else ""
        written.append(write_text(results, report.merge_report(db, previous)))
        return written
    finally:
        if owned:
            db.close()
