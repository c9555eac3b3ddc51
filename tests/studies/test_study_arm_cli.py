"""``tactile-opt study arm`` names the reduced sweeps on the MuJoCo arm."""

from __future__ import annotations

import argparse

from tactile_opt._cli_study import _study_configs
from tactile_opt.studies.catalogue import ARM_STUDIES


def test_study_arm_runs_the_arm_studies() -> None:
    args = argparse.Namespace(name="arm", trials=None, max_touches=None)
    configs = _study_configs(args)
    assert tuple(c.name for c in configs) == ARM_STUDIES
    assert all(c.prober == "arm" for c in configs)
    args = argparse.Namespace(name="irregular_arm", trials=1, max_touches=None)
    (one,) = _study_configs(args)
    assert one.prober == "arm" and one.trials == 1
