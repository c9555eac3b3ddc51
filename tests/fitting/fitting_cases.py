"""Shared data generators for the fitting tests: partial patches of the project's sizes."""

from __future__ import annotations

import numpy as np

from tactile_opt.geometry import Cone, Cylinder, EllipticCylinder, Plane, Sphere, Torus

#: Touch noise of the paper's sensor [m].
NOISE = 1e-3


def patch(kind: str, rng: np.random.Generator, n: int) -> tuple[object, np.ndarray]:
    """A ground-truth primitive of ``kind`` and ``n`` noise-free points on a partial patch:
    a 60° arc of a 0.115 m bore, a 50° cap (25° half-angle), a cone sector, part of an elbow,
    a 230° arc of an oval bore of eccentricity 0.5."""
    if kind == "plane":
        prim = Plane([0.1, -0.2, 0.3], [0.3, -0.2, 1.0])
        return prim, prim.sample(rng, n, radius=0.08)
    if kind == "sphere":
        prim = Sphere([0.1, -0.2, 0.3], 0.09)
        return prim, prim.sample(rng, n, direction=[1.0, 0.5, 0.2], cap_angle=np.radians(25))
    if kind == "cylinder":
        prim = Cylinder([0.1, -0.2, 0.3], [0.2, 0.3, 1.0], 0.115)
        pts = prim.sample(rng, n, angle_range=(0.0, np.pi / 3), height_range=(-0.06, 0.06))
        return prim, pts
    if kind == "cone":
        prim = Cone([0.1, -0.2, 0.3], [0.2, 0.3, 1.0], 0.45)
        return prim, prim.sample(rng, n, slant_range=(0.08, 0.2), angle_range=(0.0, 2.0))
    if kind == "torus":
        prim = Torus([0.1, -0.2, 0.3], [0.2, 0.3, 1.0], 0.25, 0.09)
        return prim, prim.sample(rng, n, major_range=(0.0, 1.2), minor_range=(-1.2, 1.8))
    if kind == "elliptic_cylinder":
        prim = EllipticCylinder.from_eccentricity(
            [0.1, -0.2, 0.3], [0.2, 0.3, 1.0], [1.0, 0.0, 0.0], 0.115, 0.5
        )
        return prim, prim.sample(rng, n, angle_range=(0.0, 4.0), height_range=(-0.06, 0.06))
    raise AssertionError(kind)


KINDS = ("plane", "sphere", "cylinder", "cone", "torus", "elliptic_cylinder")

