"""Studies: config → plan of cases → runner (resumable, parallel) → results store → figures.

>>> from tactile_opt.studies import STUDIES, plan
>>> cases = plan(STUDIES["fig5"].replace(trials=1))
>>> cases[0].id
'fig5/junction/usd/noise=0.001/irr=0/ecc=0/trial=00'
"""

from tactile_opt.studies.cases import (
    EvaluatedEnvironment,
    build_environment,
    elliptic_wall_label,
    run_case,
)
from tactile_opt.studies.catalogue import STUDIES, get_study
from tactile_opt.studies.config import StudyConfig, load_config
from tactile_opt.studies.figures import make_figures
from tactile_opt.studies.plan import Case, plan
from tactile_opt.studies.report import report_markdown, wilson_interval
from tactile_opt.studies.runner import EXECUTORS, SweepSummary, execute_case, run_study
from tactile_opt.studies.store import ResultStore, StoredCase

__all__ = [
    "EXECUTORS",
    "STUDIES",
    "Case",
    "EvaluatedEnvironment",
    "ResultStore",
    "StoredCase",
    "StudyConfig",
    "SweepSummary",
    "build_environment",
    "elliptic_wall_label",
    "execute_case",
    "get_study",
    "load_config",
    "make_figures",
    "plan",
    "report_markdown",
    "run_case",
    "run_study",
    "wilson_interval",
]
