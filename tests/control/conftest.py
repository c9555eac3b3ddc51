"""A small tuning problem shared by the control tests (compiled once per session)."""

from __future__ import annotations

import jax
import numpy as np
import pytest

from tactile_opt.control import RolloutConfig, TuningProblem, arm_model, sample_scenarios
from tactile_opt.sim import ArmKinematics

#: Rollouts long enough for every scenario to touch and declare (gaps 1-2 mm at 3-4 cm/s).
N_TICKS = 60


@pytest.fixture(scope="session", autouse=True)
def _jax_compilation_cache(pytestconfig):
    """Keep compiled rollouts between test runs (the gradient's first compile takes ~30 s on
    this machine; cached, ~1 s): in pytest's cache folder, or in the system's temporary folder
    when the cache plugin is off (``-p no:cacheprovider``)."""
    import tempfile
    from pathlib import Path

    cache = getattr(pytestconfig, "cache", None)
    folder = (
        cache.mkdir("jax") if cache is not None else Path(tempfile.gettempdir()) / "tactile-opt-jax"
    )
    jax.config.update("jax_compilation_cache_dir", str(folder))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.5)


@pytest.fixture(scope="session")
def arm() -> ArmKinematics:
    return ArmKinematics(shoulder=(0.0, 0.0, 0.0))


@pytest.fixture(scope="session")
def problem(arm) -> TuningProblem:
    scenarios = sample_scenarios(
        arm, 3, rng=np.random.default_rng(1), gap=(0.001, 0.002), speed=(0.03, 0.04)
    )
    return TuningProblem(
        arm_model(arm), scenarios, key=jax.random.key(0), config=RolloutConfig(n_ticks=N_TICKS)
    )
