"""The final map in plain values (:class:`FittedMap`), and the environment it describes.

A map surface carries its wall primitive (the tip-centre fit offset by the tip radius, see
:mod:`~tactile_opt.maps.wall`), the tip-centre primitive the arm runs on, the standard
deviations of its named dimensions, their 95 % intervals (per dimension and simultaneous over
the map, Šidák), its relations and the indices of its supporting touches.

The free space is inferred from the surfaces' free sides: the union of the bores touched from
inside, intersected with the free half-space of each plane, minus the surfaces touched from
outside. A cylinder tangent to a sphere (the sphere closing the bore) keeps only its part on
the side of its touches, cut at the sphere's centre; the other primitives are unbounded (a
fitted bore goes on beyond its last touch).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt._intervals import Z95
from tactile_opt._validation import FloatArray
from tactile_opt.errors import InvalidInputError

if TYPE_CHECKING:
    from tactile_opt.environments import Environment
    from tactile_opt.exploration.record import MappedSummary
    from tactile_opt.geometry import Primitive
    from tactile_opt.probing.workspace import Workspace
    from tactile_opt.segmentation.relations import RelationLink

__all__ = ["FittedMap", "MapSurface", "relation_entries", "surface_label"]



def surface_label(kind: str, pid: int) -> str:
    """The label of map primitive ``pid`` in a map file (``"cylinder_3"``)."""
    return f"{kind}_{int(pid)}"


def relation_entries(
    relations: Sequence[RelationLink], labels: dict[int, str]
) -> tuple[tuple[str, str], ...]:
    """``(relation, partner_label)`` of each :class:`RelationLink` (partner by primitive id,
    labelled through ``labels``)."""
    out = []
    for rel in relations:
        out.append((rel.relation, labels.get(rel.partner, str(rel.partner))))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class MapSurface:
    """One surface of a map.

    Parameters
    ----------
    label : str
        Its label in the map file (:func:`surface_label`).
    wall : Primitive
        The wall (the tip-centre fit offset by the tip radius).
    tip : Primitive
        The surface the tip centre runs on (the fit itself).
    side : int
        +1: the free space is in the wall's solid (a bore); -1: outside it.
    std : dict of str to float
        Standard deviations of the named dimensions [m, rad].
    n_points : int
        Supporting touches.
    point_indices : tuple of int
        Their indices in the map's touches.
    relations : tuple of (str, str)
        ``(relation name, partner label)``.
    """

    label: str
    wall: Primitive
    tip: Primitive
    side: int
    std: dict[str, float]
    n_points: int
    point_indices: tuple[int, ...] = ()
    relations: tuple[tuple[str, str], ...] = ()

    @property
    def kind(self) -> str:
        """The primitive kind."""
        return self.wall.kind

    @property
    def dimensions(self) -> dict[str, float]:
        """The wall's named dimensions [m, rad]."""
        return self.wall.dimensions()

    def interval(self, z: float = Z95) -> dict[str, tuple[float, float]]:
        """``[lo, hi]`` of each dimension at ``± z σ`` (default: the 95 % interval)."""
        return {
            k: (v - z * self.std.get(k, np.inf), v + z * self.std.get(k, np.inf))
            for k, v in self.dimensions.items()
        }


@dataclass(frozen=True, eq=False)
class FittedMap:
    """A map: its surfaces, the touches that support them and how they were made.

    Parameters
    ----------
    surfaces : tuple of MapSurface
    touches : (T, 3) ndarray
        Measured tip-centre touches [m].
    sigma : float
        Noise level the map assumes [m].
    tolerance : float
        Relative tolerance of identification it was made with.
    tip_radius : float
        Radius of the ball tip [m] (0 for a point probe).
    source : str
        What made it (a run, a touch log).
    workspace : Workspace, optional
        The arm's workspace (the environment's, or one spanning the touches).
    start : (3,) ndarray, optional
        A free start point [m].
    """

    surfaces: tuple[MapSurface, ...]
    touches: FloatArray
    sigma: float
    tolerance: float
    tip_radius: float = 0.0
    source: str = ""
    workspace: Workspace | None = None
    start: FloatArray | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = np.asarray(self.touches, dtype=float).reshape(-1, 3)
        object.__setattr__(self, "touches", t)
        object.__setattr__(self, "surfaces", tuple(self.surfaces))
        labels = [s.label for s in self.surfaces]
        if len(set(labels)) != len(labels):
            raise InvalidInputError(f"FittedMap: duplicate surface labels {labels}")

    @property
    def kinds(self) -> list[str]:
        """The kinds of the surfaces, sorted."""
        return sorted(s.kind for s in self.surfaces)

    @classmethod
    def from_summaries(
        cls, summaries: Sequence[MappedSummary], touches: FloatArray, **fields: Any
    ) -> FittedMap:
        """The map of the record's :class:`~tactile_opt.exploration.record.MappedSummary`
        values (their ``params`` are the walls', ``tip_params`` the tip centre's)."""
        from tactile_opt.geometry import primitive_from_params

        labels = {p.id: surface_label(p.kind, p.id) for p in summaries}
        surfaces = tuple(
            MapSurface(
                label=labels[p.id],
                wall=primitive_from_params(p.kind, p.params),
                tip=primitive_from_params(
                    p.kind, p.tip_params if p.tip_params is not None else p.params
                ),
                side=int(p.side),
                std=dict(p.std),
                n_points=int(p.n_points),
                point_indices=tuple(int(i) for i in p.point_indices),
                relations=relation_entries(p.relations, labels),
            )
            for p in summaries
        )
        return cls(surfaces, touches, **fields)

    @classmethod
    def from_record(cls, record: Any, env: Environment | None, sigma: float) -> FittedMap:
        """The final map of a run (a :class:`~tactile_opt.exploration.RunRecord`) with the
        workspace and start of its environment ``env`` (None: spanning the touches) and the
        noise level ``sigma`` [m] it assumed."""
        app = np.asarray(record.approach, dtype=float).reshape(-1, 3)
        strategy = record.strategy.get("name", "?") if isinstance(record.strategy, dict) else "?"
        return cls.from_summaries(
            record.primitives,
            record.touch_points,
            sigma=float(sigma),
            tolerance=float(record.tolerance),
            tip_radius=float(record.extra.get("tip_radius", 0.0)),
            source=f"explore {record.env} / {strategy} / seed {record.seed}",
            workspace=None if env is None else env.workspace,
            start=None if env is None else np.asarray(env.start, dtype=float),
            extra={"approach": app} if len(app) == len(record.touch_points) else {},
        )

    def free_space(self) -> str:
        """The free space as a CSG expression over the surface labels (module docstring)."""
        bores = [s.label for s in self.surfaces if s.kind != "plane" and s.side > 0]
        cut = [s.label for s in self.surfaces if s.kind == "plane" and s.side > 0]
        out = [s.label for s in self.surfaces if s.side < 0]
        if bores:
            text = bores[0] if len(bores) == 1 else "(" + " | ".join(bores) + ")"
            text = " & ".join([text, *cut])
        elif cut:
            text = " & ".join(cut)
        elif out:
            text = "~" + out.pop(0)
        else:
            raise InvalidInputError("FittedMap has no surfaces: no free space to describe")
        return " - ".join([text, *out])

    def to_environment(self, name: str = "map") -> Environment:
        """The environment the map describes: its walls, the inferred free space, the
        workspace and start (:meth:`with_frame` fills them in from the touches if missing).

        Raises
        ------
        ConfigError
            If the inferred free space does not contain the start point.
        """
        from tactile_opt.environments import Environment
        from tactile_opt.environments.environment import SurfaceSpec

        frame = self if self.workspace is not None and self.start is not None else self.with_frame()
        cuts = self.sections()
        return Environment(
            name=name,
            surfaces=tuple(
                SurfaceSpec(s.label, s.wall, section=cuts.get(s.label)) for s in self.surfaces
            ),
            free_space=self.free_space(),
            workspace=frame.workspace,
            start=frame.start,
            description=f"map of {self.source}" if self.source else "map",
        )

    def sections(self) -> dict[str, Any]:
        """Axial sections inferred from the relations: a cylinder tangent to a sphere is cut at
        the sphere's centre, keeping the side its touches are on."""
        from tactile_opt.environments.sections import AxialSection

        by_label = {s.label: s for s in self.surfaces}
        out = {}
        for s in self.surfaces:
            for _name, partner in s.relations:
                other = by_label.get(partner)
                if s.kind != "cylinder" or other is None or other.kind != "sphere":
                    continue
                point, axis = np.asarray(s.wall.point), np.asarray(s.wall.axis)
                h0 = float((np.asarray(other.wall.center) - point) @ axis)
                h = (self.touches[list(s.point_indices)] - point) @ axis
                above = not len(h) or float(np.median(h)) >= h0
                out[s.label] = AxialSection(
                    point, axis, start=h0 if above else None, end=None if above else h0
                )
        return out

    def with_frame(self) -> FittedMap:
        """This map with a workspace and start spanning its touches where they are missing:
        the start is the first candidate (centroid of the touches, then of each bore's
        touches) inside the free space; the shoulder sits there, the stroke spans the touches
        along their principal direction."""
        import dataclasses

        from tactile_opt.probing.workspace import Workspace

        start = self.start if self.start is not None else self._free_start()
        ws = self.workspace
        if ws is None:
            centred = self.touches - start
            axis = np.linalg.svd(centred, full_matrices=False)[2][0] if len(centred) > 2 else None
            if axis is None:
                ws = Workspace(shoulder=start)
            else:
                proj = centred @ axis
                ws = Workspace(
                    shoulder=start + float(proj.min()) * axis,
                    stroke_axis=axis,
                    stroke=float(np.ptp(proj)),
                )
        return dataclasses.replace(self, workspace=ws, start=np.asarray(start, dtype=float))

    def _free_start(self) -> FloatArray:
        from tactile_opt.environments.expression import parse_expression

        tree = parse_expression(self.free_space())
        walls = {s.label: s.wall for s in self.surfaces}
        candidates = [self.touches.mean(axis=0)] + [
            self.touches[list(s.point_indices)].mean(axis=0)
            for s in self.surfaces
            if s.side > 0 and s.point_indices
        ]
        for c in candidates:
            if _inside(tree, walls, np.asarray(c, dtype=float)):
                return np.asarray(c, dtype=float)
        raise InvalidInputError("no free start point found for the map (give one)")


def _inside(node: Any, walls: dict[str, Primitive], x: FloatArray) -> bool:
    """Whether ``x`` lies in the CSG expression tree ``node`` over ``walls``."""
    if node.op == "leaf":
        return bool(float(np.asarray(walls[node.label].signed_distance(x)).ravel()[0]) < 0.0)
    kids = [_inside(c, walls, x) for c in node.children]
    if node.op == "union":
        return any(kids)
    if node.op == "intersection":
        return all(kids)
    if node.op == "difference":
        return kids[0] and not any(kids[1:])
    return not kids[0]  # complement
