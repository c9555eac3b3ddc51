"""Build a run from its spec: the environment, the judged ground truth, the map σ, the prober.

One builder serves the command line and the studies, so a run with the same spec and seed is
the same run wherever it starts. Every random stream is spawned from the run's seed:
``explore`` takes children 0 and 1 (probe noise, strategy), the irregular walls 2 and the arm's
encoders 3.

Registries: :data:`PROBERS` (what touches the walls); the stop rules are
:data:`~tactile_opt.exploration.STOP_RULES`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from tactile_opt.errors import ConfigError, InvalidInputError, OptionError, UnknownNameError
from tactile_opt.runs import defaults as d
from tactile_opt.runs.spec import EnvironmentSpec, RunSpec
from tactile_opt.runs.truth import EvaluatedEnvironment, elliptic_wall_label, plain

if TYPE_CHECKING:
    from tactile_opt.environments import Environment
    from tactile_opt.geometry import Primitive

__all__ = [
    "PROBERS",
    "Built",
    "ProberKind",
    "build_environment",
    "build_run",
    "judged_environment",
    "map_sigma",
    "prober_kind",
]

#: Spawn key of the irregular walls' stream under a run's seed (``explore`` uses 0 and 1).
WALL_STREAM = 2
#: Spawn key of the arm's encoder-noise stream under a run's seed.
ARM_STREAM = 3


@dataclass(frozen=True)
class ProberKind:
    """A registered prober: its options and how to build it.

    Parameters
    ----------
    name : str
        Registry name.
    description : str
        One line for ``--help``.
    options : mapping of str to (default, valid, doc)
        Its options.
    make : callable or None
        ``make(env, seed, options) -> Prober``; None: ``explore`` builds its own geometric
        probe of the judged environment with the run's noise.
    """

    name: str
    description: str
    options: Mapping[str, tuple[Any, Any, str]] = field(default_factory=dict)
    make: Callable[[Environment, int, Mapping[str, Any]], Any] | None = None

    def check(self, options: Mapping[str, Any]) -> dict[str, Any]:
        """The options that differ from their defaults, checked.

        Raises
        ------
        OptionError
            For an unknown option (listing the valid ones) or a bad value.
        """
        out = {}
        for key, value in options.items():
            if key not in self.options:
                valid = ", ".join(self.options) or "none (it takes no options)"
                raise OptionError(
                    self.name, key, f"prober {self.name!r} has no option {key!r}; valid: {valid}"
                )
            default, valid_values, _ = self.options[key]
            try:
                checked = valid_values.check(value, f"prober {self.name} option {key}")
            except InvalidInputError as exc:
                raise OptionError(self.name, key, str(exc)) from None
            if checked != default:
                out[key] = checked
        return dict(sorted(out.items()))


class _Medium:
    """Valid values of the arm's ``medium``: the presets of :data:`tactile_opt.sim.MEDIA`
    (read when first needed, so building the registry does not import the simulator)."""

    def __str__(self) -> str:
        from tactile_opt.sim.medium import MEDIA

        return f"one of {', '.join(MEDIA)}"

    def check(self, value: Any, name: str) -> str:
        from tactile_opt.sim.medium import medium_from_name

        if not isinstance(value, str):
            raise InvalidInputError(f"{name} must be a medium name ({self}), got {value!r}")
        return medium_from_name(value).name


class _ArmErrors:
    """Valid values of the arm's ``arm_errors``: the presets of
    :data:`tactile_opt.sim.arm_errors.ARM_ERROR_PRESETS` (read when first needed)."""

    def __str__(self) -> str:
        from tactile_opt.sim.arm_errors import ARM_ERROR_PRESETS

        return f"one of {', '.join(ARM_ERROR_PRESETS)}"

    def check(self, value: Any, name: str) -> str:
        from tactile_opt.sim.arm_errors import ARM_ERROR_PRESETS

        if not isinstance(value, str) or value not in ARM_ERROR_PRESETS:
            raise InvalidInputError(f"{name} must be an arm error preset ({self}), got {value!r}")
        return value


def _arm(env: Environment, seed: int, options: Mapping[str, Any]) -> Any:
    from tactile_opt.sim import MujocoProber

    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(ARM_STREAM,)))
    return MujocoProber(plain(env), rng=rng, **dict(options))


#: What can touch the walls, by name.
PROBERS: dict[str, ProberKind] = {
    "geometric": ProberKind(
        "geometric", "exact contacts with the walls plus Gaussian noise of the run's σ (fast)"
    ),
    "arm": ProberKind(
        "arm",
        "the simulated 3-DOF MuJoCo arm: encoder-only touches of its ball tip's centre; the "
        "map, offset by the tip radius to the wall, is judged against the true walls (slow)",
        {
            "medium": ("vacuum", _Medium(), "fluid around the arm"),
            "arm_errors": (
                "ideal",
                _ArmErrors(),
                "how the simulated robot differs from its model (tactile_opt.sim.arm_errors)",
            ),
            "robot_seed": (0, d.Range(0, None, integer=True), "seed of the drawn robot instance"),
        },
        _arm,
    ),
}


def prober_kind(name: str) -> ProberKind:
    """The registered prober ``name``.

    Raises
    ------
    UnknownNameError
        Listing the valid names.
    """
    if not isinstance(name, str) or name not in PROBERS:
        raise UnknownNameError("prober", name, PROBERS)
    return PROBERS[name]


def build_environment(spec: EnvironmentSpec, seed: int) -> Environment:
    """The environment of ``spec``: the named one, with irregular walls (drawn from the run's
    wall stream) and an elliptic bore as the spec says. With an eccentricity > 0 the bore's
    ground truth is the elliptic cylinder itself (of the original bore's mean radius): the
    oracle accepts an elliptic cylinder with both semi-axes within tolerance or, as the paper
    scores it, the cylinder of the mean radius
    (:meth:`~tactile_opt.kinds.base.PrimitiveKind.stand_ins`). A fitting family named without
    ``@DRAW`` is drawn with the run's seed (``tactile-opt env show FAMILY --seed SEED`` shows
    the same draw)."""
    from tactile_opt.environments import get
    from tactile_opt.geometry import Cylinder

    env = get(spec.name, seed=seed)
    if spec.irregularity > 0:
        wall_seed = np.random.SeedSequence(seed, spawn_key=(WALL_STREAM,))
        env = env.with_irregular_walls(
            spec.irregularity,
            correlation_length=spec.correlation_length,
            seed=int(wall_seed.generate_state(1)[0]),
        )
    if spec.eccentricity > 0:
        label = elliptic_wall_label(env, spec.elliptic_wall)
        circle = env.surface_spec(label).primitive
        if not isinstance(circle, Cylinder):
            raise ConfigError(f"wall {label!r} of {env.name!r} is a {circle.kind}, not a cylinder")
        env = env.with_elliptic_bore(label, spec.eccentricity)
    return env


def judged_environment(
    spec: EnvironmentSpec, seed: int, env: Environment, tip_radius: float
) -> Environment:
    """The surface the centre of a ball tip of ``tip_radius`` [m] runs on: ``env`` (from
    :func:`build_environment`) eroded by the tip radius, and for an elliptic bore the
    mean-radius circle eroded alike. The map is judged against the true walls (its fits offset
    back by the tip radius, :mod:`tactile_opt.maps.wall`); this is what the tip-centre fits
    themselves approximate (the map σ is taken on it)."""
    if tip_radius == 0.0:
        return env
    if isinstance(env, EvaluatedEnvironment):
        eroded = plain(env).eroded(tip_radius)
        circular = build_environment(dataclasses.replace(spec, eccentricity=0.0), seed)
        circular = circular.eroded(tip_radius)
        truth = {label: circular.surface_spec(label).primitive for label in env.evaluation_truth}
        return EvaluatedEnvironment.wrap(eroded, truth)
    return env.eroded(tip_radius)


def map_sigma(spec: RunSpec, env: Environment) -> float:
    """The noise level the map is told [m]: the touch noise combined with the walls' expected
    deviation from ideal primitives.

    ``sqrt(max(noise, MIN_SIGMA)² + Σ dev²)`` with, for irregular walls,
    ``dev = irregularity × r`` (r the largest wall radius of ``env``'s ground truth). A robot
    mapping a rough bore is configured with the roughness it expects; with the touch noise alone
    the map's 3σ gates would split any wall rougher than a millimetre into fragments. An
    elliptic bore adds nothing: the map has a kind for it (the segmentation's replacement pass
    turns the cylinders it is first mapped as into an elliptic cylinder).
    """

    dev2 = 0.0
    radii = [
        v for p in env.ground_truth.values() for k, v in p.dimensions().items() if "radius" in k
    ]
    if spec.environment.irregularity > 0 and radii:
        dev2 += (spec.environment.irregularity * max(radii)) ** 2
    return float(np.sqrt(max(spec.noise, d.MIN_SIGMA) ** 2 + dev2))


@dataclass(frozen=True, eq=False)
class Built:
    """A run's parts, ready for :func:`~tactile_opt.exploration.explore`.

    Parameters
    ----------
    spec : RunSpec
    seed : int
    walls : Environment
        What the probe touches.
    judged : Environment
        What the map is judged against: the true walls (with the mean circle of an elliptic
        bore as its truth); a ball tip's map is offset to the wall before it is judged.
    sigma : float
        Noise level the map assumes [m] (:func:`map_sigma`).
    prober : Prober or None
        The prober (None: ``explore``'s geometric probe of ``judged``).
    """

    spec: RunSpec
    seed: int
    walls: Environment
    judged: Environment
    sigma: float
    prober: Any

    @property
    def truth(self) -> dict[str, Primitive]:
        """The judged ground truth, wall by wall."""
        return self.judged.ground_truth

    @property
    def elliptic_label(self) -> str | None:
        """The wall an eccentricity makes elliptic (also at e = 0), if the environment has one."""
        from tactile_opt.geometry import EllipticCylinder

        if isinstance(self.judged, EvaluatedEnvironment):
            (label,) = self.judged.evaluation_truth
            return str(label)
        if self.spec.environment.eccentricity > 0:
            for surface in self.judged.walls:
                if isinstance(surface.primitive, EllipticCylinder):
                    return surface.label
        try:
            return elliptic_wall_label(self.judged, self.spec.environment.elliptic_wall)
        except ConfigError:
            return None


def build_run(spec: RunSpec, seed: int) -> Built:
    """Build the run of ``spec`` with ``seed``.

    Raises
    ------
    ConfigError
        If the environment variant cannot be built (e.g. an eccentricity without a cylinder).
    """
    seed = d.SEED_RANGE.check(seed, "seed", ConfigError)
    walls = build_environment(spec.environment, seed)
    kind = prober_kind(spec.prober.name)
    prober = None if kind.make is None else kind.make(walls, seed, spec.prober.options)
    # the map is the wall (the tip-centre fits offset by the tip radius, see
    # tactile_opt.maps.wall), judged against the true walls; the map σ is that of the surface
    # the tip centre runs on
    sigma_env = walls
    if prober is not None:
        sigma_env = judged_environment(spec.environment, seed, walls, float(prober.tip_radius))
    return Built(spec, seed, walls, walls, map_sigma(spec, sigma_env), prober)
