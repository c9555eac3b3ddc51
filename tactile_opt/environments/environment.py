"""Environments: the free space the probe moves in, its walls, and the arm's workspace.

An environment is a declarative value: labelled primitives (:class:`SurfaceSpec`), a CSG
expression over their labels giving the *free space* (see
:mod:`tactile_opt.environments.expression`), the arm's :class:`~tactile_opt.probing.workspace.
Workspace` (its base pose and reach) and a start point of the tip. The wall is the boundary of
the free space. Variants (irregular walls, an elliptic bore, a probe tip of finite radius) are
new environments derived from the same description, so every one of them can be saved to TOML
and reloaded.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from tactile_opt._validation import (
    MAX_COORDINATE,
    FloatArray,
    Range,
    as_points,
    as_positive,
    as_seed,
    as_vector3,
)
from tactile_opt.environments.expression import (
    Node,
    leaf_labels,
    parse_expression,
    polarities,
)
from tactile_opt.environments.sections import AngularSection, AxialSection, Section, cap_label
from tactile_opt.environments.workspace import Workspace
from tactile_opt.errors import (
    ConfigError,
    OutsideFreeSpaceError,
    OutsideWorkspaceError,
)
from tactile_opt.geometry import Cylinder, EllipticCylinder, Primitive
from tactile_opt.geometry._events import MERGE_TOL, surface_scale
from tactile_opt.geometry.offset import offset_primitive

if TYPE_CHECKING:
    from tactile_opt.geometry.csg import ArcHits, RayHits, Solid

__all__ = ["Environment", "IrregularWall", "SurfaceSpec"]

#: Points along the shoulder's stroke checked to lie in the free space.
_STROKE_SAMPLES = 65
_LABEL_OK = "letters, digits and '_' (not starting with a digit)"
#: Irregularity fractions (of a wall's radius): finite, >= 0 (no strings, booleans or complex).
_FRACTION = Range(0.0, None)
#: Tip radii [m] an environment may be eroded by.
_TIP_RADIUS = Range(0.0, MAX_COORDINATE)


@dataclass(frozen=True)
class IrregularWall:
    """A seeded smooth random perturbation of a wall along its normal.

    Parameters
    ----------
    fraction : float
        Standard deviation of the displacement as a fraction of ``reference_size``
        (0.01 is the paper's "1 % σ variation").
    correlation_length : float
        Correlation length of the displacement field [m].
    seed : int
        Seed of the field (the same seed gives the same wall).
    reference_size : float, optional
        Size the fraction refers to [m]; default the primitive's radius (its first dimension).
    """

    fraction: float
    correlation_length: float = 0.05  # [m]
    seed: int = 0
    reference_size: float | None = None  # [m]

    def __post_init__(self) -> None:
        frac = _FRACTION.check(self.fraction, "irregular fraction")
        object.__setattr__(self, "fraction", frac)
        object.__setattr__(
            self,
            "correlation_length",
            as_positive(self.correlation_length, "irregular correlation_length"),
        )
        object.__setattr__(self, "seed", as_seed(self.seed, "irregular seed"))
        if self.reference_size is not None:
            object.__setattr__(
                self, "reference_size", as_positive(self.reference_size, "reference_size")
            )

    def sigma_for(self, primitive: Primitive) -> float:
        """Standard deviation of the displacement on ``primitive`` [m]."""
        if self.reference_size is not None:
            return self.fraction * self.reference_size
        dims = primitive.dimensions()
        if not dims:
            raise ConfigError(
                f"an irregular {primitive.kind} needs an explicit reference_size (it has no radius)"
            )
        return self.fraction * next(iter(dims.values()))


@dataclass(frozen=True)
class SurfaceSpec:
    """A labelled primitive of an environment.

    Parameters
    ----------
    label : str
        Unique name, used in the CSG expression and as the ground-truth label of touches.
    primitive : Primitive
        The ideal primitive (its solid is where its signed distance is negative).
    wall : bool
        Whether the primitive is a physical wall to be mapped (``False`` for construction
        half-spaces that trim other primitives and never bound the free space themselves).
    irregular : IrregularWall, optional
        A random perturbation of the wall.
    section : AxialSection or AngularSection, optional
        Keep only a finite section of the primitive's solid (see
        :mod:`tactile_opt.environments.sections`); its cut planes are construction surfaces.
    """

    label: str
    primitive: Primitive
    wall: bool = True
    irregular: IrregularWall | None = None
    section: Section | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.label, str) or not self.label.isidentifier():
            raise ConfigError(f"surface label {self.label!r} must use {_LABEL_OK}")
        if not isinstance(self.primitive, Primitive):
            raise ConfigError(
                f"surface {self.label!r}: primitive must be a Primitive, got "
                f"{type(self.primitive).__name__}"
            )
        if self.section is not None:
            if not isinstance(self.section, AxialSection | AngularSection):
                raise ConfigError(
                    f"surface {self.label!r}: section must be an AxialSection or an "
                    f"AngularSection, got {type(self.section).__name__}"
                )
            try:
                self.section.check(self.primitive)
            except ConfigError as exc:
                raise ConfigError(f"surface {self.label!r}: {exc}") from None

    def cap_labels(self) -> tuple[str, ...]:
        """Labels of this surface's section cuts (construction planes), empty if none."""
        if self.section is None:
            return ()
        return tuple(cap_label(self.label, end) for end, _ in self.section.caps())

    def surface(self) -> Any:
        """The surface the probe touches: the primitive, or its perturbed version."""
        if self.irregular is None or self.irregular.fraction == 0.0:
            return self.primitive
        from tactile_opt.geometry.perturbation import PerturbedSurface

        return PerturbedSurface(
            self.primitive,
            sigma=self.irregular.sigma_for(self.primitive),
            correlation_length=self.irregular.correlation_length,
            seed=self.irregular.seed,
        )


def _spec_solid(spec: SurfaceSpec, polarity: int, tol: float) -> Solid:
    """The solid of one surface: its leaf, cut to its section. Construction leaves get a
    membership margin of ``tol`` [m] towards the free space (see ``Leaf.margin``), so that a
    shared face of two pieces is free space even where their planes differ by rounding."""
    from tactile_opt.geometry import csg

    margin = tol if polarity > 0 else -tol
    own = csg.leaf(spec.surface(), spec.label, margin=0.0 if spec.wall else margin)
    if spec.section is None:
        return own
    caps = [
        csg.leaf(plane, cap_label(spec.label, end), margin=margin)
        for end, plane in spec.section.caps()
    ]
    join = csg.intersection if spec.section.joins_caps == "intersection" else csg.union
    return csg.intersection(own, join(*caps))


def _build_solid(
    node: Node, specs: dict[str, SurfaceSpec], pol: dict[str, int], tol: float
) -> Solid:
    from tactile_opt.geometry import csg

    if node.op == "leaf":
        return _spec_solid(specs[node.label], pol[node.label], tol)  # type: ignore[index]
    kids = [_build_solid(c, specs, pol, tol) for c in node.children]
    if node.op == "union":
        return csg.union(*kids)
    if node.op == "intersection":
        return csg.intersection(*kids)
    if node.op == "difference":
        return csg.difference(kids[0], kids[1])
    return csg.complement(kids[0])


@dataclass(frozen=True, eq=False)
class Environment:
    """The free space of a probing task and the arm that explores it.

    Parameters
    ----------
    name : str
        Short name (``"junction"``, ``"generic"``, ...).
    surfaces : tuple of SurfaceSpec
        The labelled primitives.
    free_space : str
        CSG expression over the labels (e.g. ``"main_bore | (lateral_bore & lateral_cut)"``).
    workspace : Workspace
        Reach of the arm (its shoulder and yaw axis are the robot base pose).
    start : (3,) array_like
        Initial tip position [m]; must lie in the free space and the workspace.
    description : str
        Human description, with the reasons for the chosen dimensions.
    """

    name: str
    surfaces: tuple[SurfaceSpec, ...]
    free_space: str
    workspace: Workspace
    start: FloatArray
    description: str = ""
    _tree: Node = field(init=False, repr=False)
    _solid: Any = field(init=False, repr=False, default=None)

    def __post_init__(self) -> None:
        self._check_types()
        if not self.surfaces:
            raise ConfigError(f"environment {self.name!r} has no surfaces")
        labels = [s.label for s in self.surfaces]
        dupes = sorted({lab for lab in labels if labels.count(lab) > 1})
        if dupes:
            raise ConfigError(f"environment {self.name!r}: duplicate labels {dupes}")
        try:
            tree = parse_expression(self.free_space)
        except ConfigError as exc:
            raise ConfigError(f"environment {self.name!r}: free_space: {exc}") from None
        used = leaf_labels(tree)
        unknown = sorted(set(used) - set(labels))
        if unknown:
            raise ConfigError(
                f"environment {self.name!r}: free_space names unknown labels {unknown}; "
                f"defined: {', '.join(labels)}"
            )
        repeated = sorted({lab for lab in used if used.count(lab) > 1})
        if repeated:
            raise ConfigError(
                f"environment {self.name!r}: free_space uses labels more than once: {repeated}"
            )
        unused = sorted(set(labels) - set(used))
        if unused:
            raise ConfigError(
                f"environment {self.name!r}: surfaces not used in free_space: {unused}"
            )
        caps = [c for s in self.surfaces for c in s.cap_labels()]
        clash = sorted(set(caps) & set(labels))
        if clash:
            raise ConfigError(
                f"environment {self.name!r}: labels {clash} are taken by section cuts"
            )
        object.__setattr__(self, "_tree", tree)
        object.__setattr__(self, "start", as_vector3(self.start, f"{self.name} start"))
        if not isinstance(self.workspace, Workspace):
            raise ConfigError(f"environment {self.name!r}: workspace must be a Workspace")
        self._check_shoulder()
        if not self.contains(self.start[None, :])[0]:
            raise OutsideFreeSpaceError(
                f"environment {self.name!r}: start {self.start.tolist()} is not in the free space"
            )
        if not self.workspace.contains(self.start[None, :])[0]:
            raise OutsideWorkspaceError(
                f"environment {self.name!r}: start {self.start.tolist()} is outside the workspace"
            )

    def _check_types(self) -> None:
        """The name and expression are strings, the surfaces a sequence of SurfaceSpecs."""
        if not isinstance(self.name, str):
            raise ConfigError(f"environment name must be a string, got {self.name!r}")
        if isinstance(self.surfaces, str | bytes | Mapping) or not isinstance(
            self.surfaces, Sequence
        ):
            raise ConfigError(
                f"environment {self.name!r}: surfaces must be a sequence of SurfaceSpec, "
                f"got {type(self.surfaces).__name__}"
            )
        object.__setattr__(self, "surfaces", tuple(self.surfaces))
        for s in self.surfaces:
            if not isinstance(s, SurfaceSpec):
                raise ConfigError(
                    f"environment {self.name!r}: surfaces must be SurfaceSpec, got {s!r}"
                )
        if not isinstance(self.free_space, str):
            raise ConfigError(
                f"environment {self.name!r}: free_space must be a string, got {self.free_space!r}"
            )

    def _check_shoulder(self) -> None:
        """The shoulder's whole stroke must lie in the free space (the arm's base is there)."""
        ws = self.workspace
        s = np.linspace(0.0, ws.stroke, _STROKE_SAMPLES if ws.stroke > 0 else 1)
        pts = ws.shoulder + s[:, None] * ws.stroke_axis
        inside = self.contains(pts)
        if inside.all():
            return
        bad = pts[int(np.argmin(inside))]
        where = "the shoulder" if ws.stroke == 0 else "the shoulder's stroke"
        toward = bad - self.start
        dist = float(np.linalg.norm(toward))
        beyond = ""
        if dist > 0:
            hits = self.cast_rays(self.start, toward / dist, max_distance=dist)
            if hits.hit[0]:
                t = float(hits.t[0])
                beyond = f", beyond surface {hits.labels[0]!r} ({t:.3g} m from the start)"
        raise OutsideFreeSpaceError(
            f"environment {self.name!r}: {where} reaches {np.round(bad, 6).tolist()}, which "
            f"is not in the free space{beyond}"
        )

    # -- the free space -------------------------------------------------------------------
    @property
    def solid(self) -> Solid:
        """The free space as a CSG :class:`~tactile_opt.geometry.csg.Solid` (built once)."""
        if self._solid is None:
            specs = {s.label: s for s in self.surfaces}
            scale = max(1.0, *(surface_scale(s.primitive) for s in self.surfaces))
            tol = MERGE_TOL * scale
            solid = _build_solid(self._tree, specs, polarities(self._tree), tol)
            object.__setattr__(self, "_solid", solid)
        return self._solid

    @property
    def labels(self) -> tuple[str, ...]:
        """Labels of all surfaces."""
        return tuple(s.label for s in self.surfaces)

    @property
    def walls(self) -> tuple[SurfaceSpec, ...]:
        """The surfaces that are physical walls (the ground truth to identify)."""
        return tuple(s for s in self.surfaces if s.wall)

    @property
    def construction_labels(self) -> tuple[str, ...]:
        """Labels of the leaves that must never bound the free space: the ``wall = false``
        surfaces and every section's cuts (``<label>__start``, ``<label>__end``)."""
        out = [s.label for s in self.surfaces if not s.wall]
        out += [c for s in self.surfaces for c in s.cap_labels()]
        return tuple(out)

    @property
    def ground_truth(self) -> dict[str, Primitive]:
        """The ideal primitive of every wall, by label."""
        return {s.label: s.primitive for s in self.walls}

    def surface_spec(self, label: str) -> SurfaceSpec:
        """The :class:`SurfaceSpec` of ``label`` (UnknownNameError lists the valid labels)."""
        for s in self.surfaces:
            if s.label == label:
                return s
        from tactile_opt.errors import UnknownNameError

        raise UnknownNameError(f"surface label of {self.name!r}", label, self.labels)

    def contains(self, points: ArrayLike) -> np.ndarray:
        """Mask of points strictly inside the free space, shape (N,)."""
        return np.asarray(self.solid.contains(as_points(points)), dtype=bool)

    def signed_distance(self, points: ArrayLike) -> FloatArray:
        """CSG signed distance to the wall (negative in free space), shape (N,) [m]."""
        return self.solid.signed_distance(as_points(points))

    def cast_rays(
        self, origins: ArrayLike, directions: ArrayLike, *, max_distance: float | ArrayLike = np.inf
    ) -> RayHits:
        """First wall crossing along rays (exact; see ``Solid.cast_rays``)."""
        return self.solid.cast_rays(origins, directions, max_distance=max_distance)

    def cast_arcs(
        self,
        starts: ArrayLike,
        centers: ArrayLike,
        axes: ArrayLike,
        *,
        max_angle: float | ArrayLike = 2 * np.pi,
    ) -> ArcHits:
        """First wall crossing along circular arcs (exact; see ``Solid.cast_arcs``)."""
        return self.solid.cast_arcs(starts, centers, axes, max_angle=max_angle)

    # -- variants ---------------------------------------------------------------------------
    def _replace(self, **changes: Any) -> Environment:
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init}
        fields.update(changes)
        return Environment(**fields)

    def with_surfaces(self, *replacements: SurfaceSpec, name: str | None = None) -> Environment:
        """A copy with the surfaces of the same labels replaced."""
        by_label = {s.label: s for s in replacements}
        unknown = sorted(set(by_label) - set(self.labels))
        if unknown:
            raise ConfigError(f"no surfaces {unknown} in environment {self.name!r}")
        new = tuple(by_label.get(s.label, s) for s in self.surfaces)
        return self._replace(surfaces=new, name=name or self.name)

    def with_irregular_walls(
        self,
        fraction: float,
        *,
        correlation_length: float = 0.05,
        seed: int = 0,
        labels: tuple[str, ...] | None = None,
    ) -> Environment:
        """Perturb walls (default: every curved wall) by a smooth random field of standard
        deviation ``fraction`` × the wall's radius (independent seeds per wall, spawned from
        ``seed``)."""
        seed = as_seed(seed)
        fraction = _FRACTION.check(fraction, "irregular fraction")
        chosen = (
            labels
            if labels is not None
            else tuple(s.label for s in self.walls if s.primitive.dimensions())
        )
        seeds = np.random.SeedSequence(seed).generate_state(len(chosen))
        specs = []
        for lab, sub in zip(chosen, seeds, strict=True):
            spec = self.surface_spec(lab)
            irr = IrregularWall(fraction, correlation_length, int(sub))
            specs.append(dataclasses.replace(spec, irregular=irr))
        return self.with_surfaces(*specs)

    def with_elliptic_bore(
        self, label: str, eccentricity: float, *, major_direction: ArrayLike | None = None
    ) -> Environment:
        """Replace the cylinder ``label`` by an elliptic cylinder of the same mean radius and
        the given eccentricity (e = 0.5: semi-axes ≈ 107 % and 93 % of the radius)."""
        spec = self.surface_spec(label)
        cyl = spec.primitive
        if not isinstance(cyl, Cylinder):
            raise ConfigError(f"surface {label!r} is a {cyl.kind}, not a cylinder")
        if major_direction is None:
            from tactile_opt.geometry.frames import orthonormal_frame

            major_direction = orthonormal_frame(cyl.axis)[0]
        ell = EllipticCylinder.from_eccentricity(
            cyl.point, cyl.axis, major_direction, cyl.radius, eccentricity
        )
        return self.with_surfaces(dataclasses.replace(spec, primitive=ell))

    def eroded(self, tip_radius: float) -> Environment:
        """The free space available to the *centre* of a ball tip of ``tip_radius`` [m].

        Each wall is offset towards the free space by the radius (inward for solids that
        make up the free space, outward for those cut out of it): the tip centre touches this
        eroded wall exactly when the ball touches the real one (away from edges). Construction
        surfaces and section cuts stay where they are: they join pieces on shared faces, and
        moving them would open a gap (a phantom wall) between the pieces.
        """
        r = _TIP_RADIUS.check(tip_radius, "tip_radius [m]")
        if r == 0.0:
            return self
        pol = polarities(self._tree)
        specs = []
        for s in self.surfaces:
            if not s.wall:  # construction surfaces stay: a shared face must not open a gap
                specs.append(s)
                continue
            irr = s.irregular
            if irr is not None and irr.reference_size is None and irr.fraction > 0:
                # keep the displacement field of the real wall
                ref = next(iter(s.primitive.dimensions().values()))
                irr = dataclasses.replace(irr, reference_size=ref)
            moved = offset_primitive(s.primitive, -pol[s.label] * r)
            specs.append(dataclasses.replace(s, primitive=moved, irregular=irr))
        return self._replace(surfaces=tuple(specs), name=f"{self.name}~tip{r:g}")
