"""Small environments for the simulator tests: a flat floor."""

from __future__ import annotations

import pytest

from tactile_opt.environments.environment import Environment, SurfaceSpec
from tactile_opt.geometry import Plane
from tactile_opt.probing import Workspace


@pytest.fixture
def floor_env() -> Environment:
    """Free space above a floor at z = -0.3; the shoulder at the origin."""
    return Environment(
        name="floor",
        surfaces=(SurfaceSpec("floor", Plane([0.0, 0.0, -0.3], [0.0, 0.0, -1.0])),),
        free_space="floor",
        workspace=Workspace(shoulder=(0.0, 0.0, 0.0)),
        start=(0.0, 0.05, -0.26),
    )
