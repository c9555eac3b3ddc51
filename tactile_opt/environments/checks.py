"""What an environment means: which walls the arm reaches, and construction surfaces that leak.

A file can be well-formed and still describe something its author did not mean. These checks
sample what a probe can do — straight probe paths from points of the free space inside the
workspace, cut where they leave the workspace, as :meth:`GeometricProbe.move_line
<tactile_opt.probing.probe.GeometricProbe.move_line>` moves — and count where they end:

* the **reachable fraction** of a wall is the fraction of those paths whose first contact is
  on that wall. A wall under :data:`MIN_REACH_FRACTION` gets an
  :class:`~tactile_opt.errors.EnvironmentWarning`: random probing would put fewer than one touch
  in fifty on it, and a wall the arm cannot reach can never be identified (the oracle would wait
  for it until the touch limit);
* a **construction surface** (``wall = false``, or a section's cut) that any path touches
  bounds the reachable free space: the probe would touch a surface that is not part of the
  ground truth. That is an error (a :class:`~tactile_opt.errors.ConfigError` naming it): make it
  a wall, or join the pieces it cuts so that the cut lies inside the free space.

The sampling is seeded (``seed``), so a report is reproducible; with the default 2000 paths the
standard error of a fraction ``f`` is ``sqrt(f (1 - f) / 2000)`` (0.3 % at ``f = 2 %``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tactile_opt.environments.environment import Environment
from tactile_opt.errors import ConfigError, EnvironmentWarning, InvalidInputError

if TYPE_CHECKING:
    from tactile_opt.geometry.csg import RayHits

__all__ = [
    "MIN_REACH_FRACTION",
    "ReachReport",
    "check_environment",
    "probe_hits",
    "reach_report",
]

#: Reachable fraction under which a wall gets a warning (one path in fifty).
MIN_REACH_FRACTION = 0.02
#: Default number of sampled probe paths.
N_PATHS = 2000


@dataclass(frozen=True)
class ReachReport:
    """Where sampled probe paths from the workspace end.

    Attributes
    ----------
    walls : dict
        Wall label -> fraction of the paths whose first contact is on it.
    construction : dict
        Construction leaf label (a ``wall = false`` surface or a section cut ``<label>__end``)
        -> fraction of the paths that touch it (0 in a correct environment).
    no_contact : float
        Fraction of the paths that leave the workspace without a contact.
    n_paths : int
        Number of sampled paths.
    seed : int
        Seed of the sampling.
    """

    walls: dict[str, float]
    construction: dict[str, float]
    no_contact: float
    n_paths: int
    seed: int

    def low_walls(self, threshold: float = MIN_REACH_FRACTION) -> list[str]:
        """Labels of the walls reached by fewer than ``threshold`` of the paths."""
        return [lab for lab, f in self.walls.items() if f < threshold]

    def leaks(self) -> list[str]:
        """Labels of the construction surfaces some path touches."""
        return [lab for lab, f in self.construction.items() if f > 0]

    def to_dict(self) -> dict[str, object]:
        """JSON-ready form."""
        return {
            "walls": dict(self.walls),
            "construction": dict(self.construction),
            "no_contact": self.no_contact,
            "n_paths": self.n_paths,
            "seed": self.seed,
        }


def probe_hits(env: Environment, n_paths: int, seed: int = 0) -> RayHits:
    """First contacts of ``n_paths`` straight probe paths from the workspace.

    Start points are uniform in the free space inside the workspace, directions uniform on
    the sphere; each path ends where it leaves the workspace. Returns the
    :class:`~tactile_opt.geometry.csg.RayHits` of the paths that start with room to move (at most
    ``n_paths``).

    Raises
    ------
    InvalidInputError
        For a non-positive ``n_paths``.
    DegenerateError
        If the free space and the workspace hardly overlap.
    """
    if isinstance(n_paths, bool) or not isinstance(n_paths, int | np.integer) or n_paths < 1:
        raise InvalidInputError(f"n_paths must be a positive integer, got {n_paths!r}")
    rng = np.random.default_rng(seed)
    ws = env.workspace
    origins = ws.sample(rng, int(n_paths), within=env.contains)
    d = rng.normal(size=(int(n_paths), 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    reach = ws.exit_distance(origins, d)
    ok = reach > 0
    return env.cast_rays(origins[ok], d[ok], max_distance=reach[ok])


def reach_report(env: Environment, *, n_paths: int = N_PATHS, seed: int = 0) -> ReachReport:
    """Sample ``n_paths`` straight probe paths from the workspace (:func:`probe_hits`) and
    count their contacts.

    Raises
    ------
    InvalidInputError
        For a non-positive ``n_paths``.
    DegenerateError
        If the free space and the workspace hardly overlap.
    """
    hits = probe_hits(env, n_paths, seed)
    labels = [lab for lab, h in zip(hits.labels, hits.hit, strict=True) if h]
    n = float(n_paths)
    walls = {s.label: labels.count(s.label) / n for s in env.walls}
    construction = {lab: labels.count(lab) / n for lab in env.construction_labels}
    return ReachReport(walls, construction, 1.0 - len(labels) / n, int(n_paths), int(seed))


def check_environment(
    env: Environment,
    *,
    n_paths: int = N_PATHS,
    seed: int = 0,
    threshold: float = MIN_REACH_FRACTION,
    source: str | None = None,
) -> ReachReport:
    """Check what ``env`` means (see the module docstring); returns the :class:`ReachReport`.

    Raises
    ------
    ConfigError
        If a construction surface bounds the reachable free space (the message names it).

    Warns
    -----
    EnvironmentWarning
        For each wall reached by fewer than ``threshold`` of the paths.
    """
    report = reach_report(env, n_paths=n_paths, seed=seed)
    where = f"{source}: " if source else ""
    leaks = report.leaks()
    if leaks:
        desc = ", ".join(f"{lab!r} ({100 * report.construction[lab]:.1f} %)" for lab in leaks)
        raise ConfigError(
            f"environment {env.name!r}: construction surface(s) {desc} bound the free space "
            "(that share of probe paths from the workspace ends on them): make such a surface "
            "a wall (wall = true), or join the pieces it cuts so that the cut lies inside "
            "the free space"
        )
    for lab in report.low_walls(threshold):
        f = report.walls[lab]
        what = "cannot reach" if f == 0 else "barely reaches"
        warnings.warn(
            EnvironmentWarning(
                f"{where}environment {env.name!r}: the arm {what} wall {lab!r} "
                f"({100 * f:.1f} % of probe paths from the workspace end on it, under "
                f"{100 * threshold:g} %): it can hardly be identified; move the shoulder or "
                "lengthen the stroke"
            ),
            stacklevel=2,
        )
    return report
