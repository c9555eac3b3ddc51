"""The GPIS baseline: the GP interpolates, paths are valid, runs are deterministic."""

from __future__ import annotations

import numpy as np

from tactile_opt.environments import generic
from tactile_opt.exploration import GpisSearch, Line, explore
from tactile_opt.exploration.gpis import ImplicitSurfaceGP

GENERIC = generic()


def test_the_gp_interpolates_and_is_certain_at_its_data() -> None:
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.1, 0.1, (20, 3))
    y = np.sin(10 * x[:, 0])
    gp = ImplicitSurfaceGP(x, y, np.full(20, 1e-4), 0.08, 0.05)
    mean, var = gp.predict(x)
    np.testing.assert_allclose(mean, y, atol=1e-3)
    assert np.all(var < 1e-6)
    _, far = gp.predict(np.array([[5.0, 5.0, 5.0]]))
    assert far[0] > 0.99 * 0.05**2  # far from data: the prior


def test_gpis_paths_are_lines_into_the_workspace_and_touch_the_wall() -> None:
    rec = explore(GENERIC, "gpis", seed=2, max_touches=25)
    assert rec.n_touches > 0
    assert np.all(np.abs(GENERIC.signed_distance(rec.true_points)) < 1e-9)
    assert np.all(GENERIC.workspace.contains(rec.path))


def test_gpis_next_path_is_a_unit_line_on_the_free_side() -> None:
    from tactile_opt.exploration import View
    from tactile_opt.segmentation import MapState

    s = GpisSearch(rng=np.random.default_rng(0))
    rec = explore(GENERIC, s, seed=1, max_touches=10)
    view = View(MapState(sigma=1e-3), rec.path[-1], GENERIC.workspace, 0.01, lambda pid: False)
    path = s.next_path(view)
    assert len(path) == 1 and isinstance(path[0], Line)
    assert np.linalg.norm(path[0].direction) == 1.0 or abs(
        np.linalg.norm(path[0].direction) - 1.0) < 1e-12
    assert path[0].direction @ s._last_free >= np.cos(s.allowed_half_angle) - 1e-12


def test_gpis_is_deterministic() -> None:
    a = explore(GENERIC, "gpis", seed=4, max_touches=15)
    b = explore(GENERIC, "gpis", seed=4, max_touches=15)
    np.testing.assert_array_equal(a.touch_points, b.touch_points)
