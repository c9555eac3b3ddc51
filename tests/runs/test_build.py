"""Building a run from its spec: registries with typed errors, the judged truth and map σ."""

from __future__ import annotations

import pytest

from tactile_opt.errors import ConfigError, UnknownNameError
from tactile_opt.exploration import STOP_RULES, STRATEGIES
from tactile_opt.exploration.registry import strategy_class
from tactile_opt.geometry import Cylinder, EllipticCylinder
from tactile_opt.kinds import lookup
from tactile_opt.runs import PROBERS, EnvironmentSpec, RunSpec, build_run
from tactile_opt.runs.build import build_environment, map_sigma, prober_kind
from tactile_opt.runs.truth import EvaluatedEnvironment


def test_registries_list_their_names_in_typed_errors() -> None:
    with pytest.raises(UnknownNameError, match="unknown prober 'robot'; valid: arm, geometric"):
        prober_kind("robot")
    with pytest.raises(UnknownNameError, match="unknown strategy 'x'; valid: best-cone, gpis"):
        strategy_class("x")
    assert list(PROBERS) == ["geometric", "arm"]
    assert list(STOP_RULES) == ["oracle", "confidence"]
    assert len(STRATEGIES) == 6


def test_an_elliptic_bore_is_judged_against_its_elliptic_truth() -> None:
    env = build_environment(EnvironmentSpec("generic", eccentricity=0.5), seed=4)
    assert not isinstance(env, EvaluatedEnvironment)
    truth = env.ground_truth["body"]
    plain = build_environment(EnvironmentSpec("generic"), seed=4)
    assert isinstance(truth, EllipticCylinder) and truth is env.surface_spec("body").primitive
    assert truth.mean_radius == pytest.approx(plain.ground_truth["body"].radius)
    (circle,) = lookup("elliptic_cylinder").stand_ins(truth)
    assert isinstance(circle, Cylinder) and circle.radius == pytest.approx(truth.mean_radius)


def test_the_map_is_told_the_touch_noise_for_an_elliptic_bore() -> None:
    """The map has a kind for the oval: no inflated σ (it once added the ellipse's rms)."""
    spec = RunSpec(environment=EnvironmentSpec("generic", eccentricity=0.5))
    built = build_run(spec, 4)
    assert built.sigma == pytest.approx(spec.noise) and built.elliptic_label == "body"


def test_irregular_walls_come_from_the_seeds_wall_stream() -> None:
    spec = EnvironmentSpec("junction", irregularity=0.01)
    a, b = build_environment(spec, 1), build_environment(spec, 2)
    seeds = lambda env: [s.irregular.seed for s in env.walls if s.irregular]  # noqa: E731
    assert seeds(a) == seeds(build_environment(spec, 1)) and seeds(a) != seeds(b)


@pytest.mark.parametrize(
    ("flat", "more_than_noise"),
    [({}, False), ({"irregularity": 0.01}, True), ({"eccentricity": 0.5, "env": "generic"}, False)],
)
def test_the_map_is_told_the_walls_roughness(flat: dict, more_than_noise: bool) -> None:
    spec = RunSpec.from_flat(flat)
    built = build_run(spec, 0)
    assert built.sigma == map_sigma(spec, built.judged)
    assert (built.sigma > spec.noise * (1 + 1e-9)) is more_than_noise


def test_a_variant_that_cannot_be_built_is_a_config_error() -> None:
    spec = RunSpec.from_flat({"env": "generic", "eccentricity": 0.5, "elliptic_wall": "cap"})
    with pytest.raises(ConfigError, match="'cap' of 'generic' is a sphere, not a cylinder"):
        build_run(spec, 0)
    with pytest.raises(ConfigError, match="seed must be an integer >= 0, got -1"):
        build_run(RunSpec(), -1)
