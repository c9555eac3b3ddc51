"""The ground truth a run is judged against, when it differs from the walls it touches.

An elliptic bore is touched as an ellipse but judged against the circle of its mean radius
(:class:`EvaluatedEnvironment`). A ball tip's map is offset by its radius to the wall and
judged against the true walls (:mod:`tactile_opt.maps.wall`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from tactile_opt.environments.environment import Environment
from tactile_opt.errors import ConfigError

if TYPE_CHECKING:
    from tactile_opt.geometry import Primitive

__all__ = ["EvaluatedEnvironment", "elliptic_wall_label", "plain"]


@dataclass(frozen=True, eq=False)
class EvaluatedEnvironment(Environment):
    """An environment judged against a different ground truth than its walls.

    The probe touches the real walls (e.g. an elliptic bore); the oracle compares the map with
    ``evaluation_truth`` (e.g. the circular cylinder of the ellipse's mean radius), label by label.
    """

    evaluation_truth: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        super().__post_init__()
        unknown = sorted(set(self.evaluation_truth) - {s.label for s in self.walls})
        if unknown:
            raise ConfigError(f"evaluation_truth names walls {unknown} not in {self.name!r}")
        object.__setattr__(self, "evaluation_truth", dict(self.evaluation_truth))

    @property
    def ground_truth(self) -> dict[str, Primitive]:
        """The walls' primitives, with those of ``evaluation_truth`` replaced."""
        truth = {s.label: s.primitive for s in self.walls}
        truth.update(self.evaluation_truth)
        return truth

    @classmethod
    def wrap(cls, env: Environment, truth: Mapping[str, Any]) -> EvaluatedEnvironment:
        """``env`` judged against ``truth`` for the labels it names."""
        fields = {f.name: getattr(env, f.name) for f in dataclasses.fields(env) if f.init}
        fields.pop("evaluation_truth", None)
        return cls(**fields, evaluation_truth=truth)


def plain(env: Environment) -> Environment:
    """The walls of ``env`` as a plain :class:`Environment` (no evaluation truth): what the
    probe touches (``Environment.eroded`` and friends rebuild plain environments)."""
    if not isinstance(env, EvaluatedEnvironment):
        return env
    return Environment(
        **{f.name: getattr(env, f.name) for f in dataclasses.fields(Environment) if f.init}
    )


def elliptic_wall_label(env: Environment, requested: str = "auto") -> str:
    """The wall made elliptic: ``requested``, or for ``"auto"`` ``main_bore`` if present, else
    the first cylindrical wall."""
    if requested != "auto":
        return requested
    if "main_bore" in env.labels:
        return "main_bore"
    for s in env.walls:
        if s.primitive.kind == "cylinder":
            return s.label
    raise ConfigError(f"environment {env.name!r} has no cylindrical wall to make elliptic")
