"""Touch sets shared by tests in several folders (importable from any test: pytest puts this
folder, the root conftest's, on the path)."""

from __future__ import annotations

import numpy as np

from tactile_opt.environments import Environment, SurfaceSpec, generic
from tactile_opt.exploration import InfoGainSearch, View
from tactile_opt.geometry import Cylinder, Plane
from tactile_opt.probing import Workspace
from tactile_opt.segmentation import MapState

#: The generic shape's pipe: body and cap radius [m], and the height of its top plate [m].
GENERIC_RADIUS = 0.115
GENERIC_TOP = 0.35


def generic_walls(
    rng: np.random.Generator, sigma: float, *, with_top: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Noisy touches on the walls of ``environments.generic()``, shuffled.

    60 touches on the cylindrical body (``0.01 < z < 0.34``), ~32 on the hemispherical cap
    (of 40 random directions, those pointing down by more than ``z = -0.2``) and, with
    ``with_top``, 30 on the top plate (``z = 0.35``, within 0.1 m of the axis). The draws do
    not depend on ``with_top`` (the plate's touches are drawn, then left out), so both sets
    of one seed share the noise-free body and cap positions.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of every draw.
    sigma : float
        Standard deviation of the isotropic touch noise [m].
    with_top : bool, optional
        Include the top plate's touches (default).

    Returns
    -------
    points : (N, 3) ndarray
        Noisy touch points [m].
    free : (N, 3) ndarray
        Unit direction from each (noise-free) touch towards the free space: the reverse of an
        approach that touched it.
    """
    phi, z = rng.uniform(0, 2 * np.pi, 60), rng.uniform(0.01, 0.34, 60)
    body = np.column_stack([GENERIC_RADIUS * np.cos(phi), GENERIC_RADIUS * np.sin(phi), z])
    u = rng.normal(size=(40, 3))
    u[:, 2] = -np.abs(u[:, 2])
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    u = u[u[:, 2] < -0.2]
    r, a = 0.1 * np.sqrt(rng.uniform(0, 1, 30)), rng.uniform(0, 2 * np.pi, 30)
    top = np.column_stack([r * np.cos(a), r * np.sin(a), np.full(30, GENERIC_TOP)])
    pts = [body, GENERIC_RADIUS * u] + ([top] if with_top else [])
    free = [-body * [1, 1, 0] / GENERIC_RADIUS, -u]
    free += [np.tile([0, 0, -1.0], (30, 1))] if with_top else []
    order = rng.permutation(sum(len(p) for p in pts))
    noisy = np.vstack(pts)[order] + rng.normal(0, sigma, (len(order), 3))
    return noisy, np.vstack(free)[order]


def bore_map(sigma: float) -> MapState:
    """A map of 20 noisy touches (seed 5) on the generic shape's body, ``0 < z < 0.3`` m: one
    cylinder."""
    rng = np.random.default_rng(5)
    phi, z = rng.uniform(0, 2 * np.pi, 20), rng.uniform(0.0, 0.3, 20)
    pts = np.column_stack([GENERIC_RADIUS * np.cos(phi), GENERIC_RADIUS * np.sin(phi), z])
    m = MapState(sigma=sigma)
    m.extend(pts + rng.normal(0, sigma, pts.shape))
    return m


def explored_generic(
    sigma: float, *, with_top: bool = True, body_above: float | None = None
) -> tuple[InfoGainSearch, View]:
    """An info-gain strategy that has travelled all of the generic shape's reachable free
    space (a 2 cm grid) and touched its walls (:func:`generic_walls` of seed 0; all three, or
    all but the top plate), with the map of those touches.

    ``body_above`` [m]: keep only the body touches above this height (so that none lies near
    the cap's north pole).
    """
    env = generic()
    pts, free = generic_walls(np.random.default_rng(0), sigma, with_top=with_top)
    if body_above is not None:
        keep = (pts[:, 2] < 0.005) | (pts[:, 2] > body_above)
        pts, free = pts[keep], free[keep]
    m = MapState(sigma=sigma)
    m.extend(pts)
    grid = np.mgrid[-0.1:0.1:0.02, -0.1:0.1:0.02, -0.1:0.34:0.02].reshape(3, -1).T
    grid = grid[env.signed_distance(grid) < -0.005]
    grid = grid[env.workspace.contains(grid)]
    strat = InfoGainSearch(rng=np.random.default_rng(1))
    pick = np.random.default_rng(2).choice(len(grid), 30, replace=False)
    strat.visited = [grid[i] for i in pick]
    strat._travelled = [grid]
    strat._free_at = {i: free[i] for i in range(len(pts))}
    return strat, View(m, grid[pick[-1]], env.workspace, 0.01, lambda pid: False)


def floor_box() -> Environment:
    """A wide room: the floor z = 0 is the wall a USD lattice grows on (the USD tests)."""
    return Environment(
        name="floor",
        surfaces=(
            SurfaceSpec("floor", Plane([0, 0, 0], [0, 0, -1.0])),
            SurfaceSpec("room", Cylinder([0, 0, 0], [0, 0, 1.0], 2.0)),
        ),
        free_space="floor & room",
        workspace=Workspace((0.0, 0.0, 0.25)),
        start=(0.0, 0.0, 0.1),
    )
