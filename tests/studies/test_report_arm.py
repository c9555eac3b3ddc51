"""The arm sweeps get their own sections in the report and their own figures."""

from __future__ import annotations

from pathlib import Path

from tactile_opt.studies import ResultStore, StudyConfig, make_figures, plan, report


def test_arm_studies_get_their_own_tables_and_figures(tmp_path: Path) -> None:
    configs = (
        StudyConfig(name="irregular_arm", environments=("junction",), strategies=("best-cone",),
                    irregularities=(0.001, 0.02), trials=2, prober="arm"),
        StudyConfig(name="eccentricity_arm", environments=("generic",),
                    strategies=("best-cone",), eccentricities=(0.0, 0.5), trials=2,
                    prober="arm"),
    )  # fmt: skip
    with ResultStore(tmp_path / "r.sqlite") as store:
        for config in configs:
            for case in plan(config, check=False):
                ok = case.trial == 0
                metrics = {
                    "touches": 30 + case.trial, "path_length_m": 2.0, "motion_time_s": 90.0,
                    "identified": ok, "cylinder_identified": ok,
                }  # fmt: skip
                store.put(case, status="done", metrics=metrics)
        text = report.report_markdown(store)
        stored = next(iter(store.iter_rows("irregular_arm")))
    assert stored.case.prober == "arm"  # the prober survives the store round-trip
    assert "## On the MuJoCo arm: irregular walls" in text and "| 2 % | best-cone | 1/2" in text
    assert "## On the MuJoCo arm: elliptic bore" in text and "| 0.5 | best-cone | 1/2" in text
    assert "## Irregular walls" not in text  # the geometric sections only with their studies
    written = make_figures(tmp_path / "r.sqlite", tmp_path / "figures")
    names = {p.name for p in written}
    assert names == {"irregular_arm_convergence.png", "irregular_arm_touches.png",
                     "eccentricity_arm.png", "results.md"}  # fmt: skip
    assert all(p.stat().st_size > 0 for p in written)
