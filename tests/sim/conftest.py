"""Small environments for the simulator tests: a flat floor and a wavy bore."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from tactile_opt.environments.environment import Environment, SurfaceSpec
from tactile_opt.geometry import Cylinder, Plane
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


@dataclass(frozen=True, eq=False)
class WavyCylinder:
    """A bore of radius ``R + A sin(k z) cos(3 φ)`` about the z axis (a stand-in for a perturbed
    wall: the simulator only needs ``_signed_distance`` and ``_normal``)."""

    radius: float = 0.115
    amplitude: float = 0.0015
    wavenumber: float = 60.0

    def _signed_distance(self, p: np.ndarray) -> np.ndarray:
        rho = np.hypot(p[:, 0], p[:, 1])
        phi = np.arctan2(p[:, 1], p[:, 0])
        return rho - self.radius - self.amplitude * np.sin(self.wavenumber * p[:, 2]) * np.cos(
            3 * phi
        )

    def _normal(self, p: np.ndarray) -> np.ndarray:
        h = 1e-7
        g = np.column_stack(
            [
                (self._signed_distance(p + h * e) - self._signed_distance(p - h * e)) / (2 * h)
                for e in np.eye(3)
            ]
        )
        return g / np.linalg.norm(g, axis=1, keepdims=True)

    def _path_roots(self, path, lo, hi):  # pragma: no cover - casting is not used
        raise NotImplementedError


@pytest.fixture
def wavy_env() -> tuple[Environment, WavyCylinder]:
    """The generic pipe whose wall the simulator sees as :class:`WavyCylinder` (planning and
    evaluation helpers still see the ideal cylinder)."""
    from tactile_opt.geometry import csg

    wavy = WavyCylinder()
    env = Environment(
        name="wavy",
        surfaces=(SurfaceSpec("body", Cylinder([0, 0, 0], [0, 0, 1], wavy.radius)),),
        free_space="body",
        workspace=Workspace(shoulder=(0.0, 0.0, 0.15)),
        start=(0.0, 0.0, 0.05),
    )
    object.__setattr__(env, "_solid", csg.leaf(wavy, "body"))  # the wall MuJoCo is built from
    return env, wavy
