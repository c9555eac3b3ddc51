"""A results store filled with fake finished cases of every study that has a report section
(for the report, figures and HTML report tests)."""

from __future__ import annotations

from tactile_opt.studies import ResultStore, StudyConfig, plan


def fill_report_store(
    store: ResultStore, *, beyond: bool = False, only: tuple[str, ...] | None = None
) -> None:
    """Fake stored results of the four paper studies (two trials each), and with ``beyond``
    of the three ``beyond_*`` ones (``only``: just the studies named)."""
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
    for name, config in configs.items():
        if only is not None and name not in only:
            continue
        for case in plan(config, check=False):
            ok = case.trial == 0
            metrics = {
                "touches": 10 + case.trial, "path_length_m": 1.0 + case.trial,
                "motion_time_s": 40.0, "identified": ok, "cylinder_identified": ok,
            }  # fmt: skip
            store.put(case, status="done", metrics=metrics)
