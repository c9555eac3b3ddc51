"""The silent mistakes of issue 21, each with its error or warning naming the surface."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from tactile_opt.environments import (
    MIN_REACH_FRACTION,
    check_environment,
    dumps,
    generic,
    junction,
    loads,
    reach_report,
)
from tactile_opt.errors import (
    ConfigError,
    EnvironmentFileError,
    EnvironmentWarning,
    InvalidInputError,
    OutsideFreeSpaceError,
)
from tactile_opt.probing import Workspace


def test_a_construction_surface_that_bounds_the_free_space_is_an_error() -> None:
    # the generic shape's top plate marked wall = false: the probe would touch it, and the
    # oracle would never know it is there
    text = dumps(generic()).replace(
        "normal = [0.0, 0.0, 1.0]\nwall = true", "normal = [0.0, 0.0, 1.0]\nwall = false"
    )
    with pytest.raises(
        EnvironmentFileError,
        match=r"top.toml: environment: environment 'generic': construction surface\(s\) 'top' "
        r"\(\d+\.\d % *\) bound the free space",
    ):
        loads(text, source="top.toml")
    env = loads(text, check=False)
    assert reach_report(env).construction["top"] > 0.01
    with pytest.raises(ConfigError, match=r"make such a surface a wall \(wall = true\)"):
        check_environment(env)


def test_a_section_cut_that_bounds_the_free_space_is_an_error() -> None:
    # the generic body cut 5 cm below the top plate: its end cut is a ceiling nobody wrote
    text = dumps(generic()).replace("start = 0.0\n", "start = 0.0\nend = 0.3\n", 1)
    with pytest.raises(EnvironmentFileError, match=r"construction surface\(s\) 'body__end'"):
        loads(text)


def test_a_shoulder_outside_the_free_space_is_an_error() -> None:
    env = junction()
    ws = dataclasses.replace(env.workspace, shoulder=np.array([0.3, 0.0, 0.0]))
    with pytest.raises(
        OutsideFreeSpaceError,
        match=r"environment 'junction': the shoulder's stroke reaches \[0.3, 0.0, 0.0\], which "
        r"is not in the free space, beyond surface 'main_bore' \(0.138 m from the start\)",
    ):
        dataclasses.replace(env, workspace=ws)
    # a stroke that leaves the bore half-way
    tilted = Workspace((0.0, 0.0, 0.0), stroke_axis=(0.3, 0.0, -1.0), stroke=1.0)
    with pytest.raises(OutsideFreeSpaceError, match=r"the shoulder's stroke reaches"):
        dataclasses.replace(env, workspace=tilted)


def test_a_wall_the_arm_cannot_reach_gets_a_warning() -> None:
    # the junction's arm fixed 0.2 m above the kick-off: the lateral bore, which leaves the
    # main bore 0.29 m below it, is out of reach
    env = junction()
    ws = Workspace((0.0, 0.0, 0.2), yaw_axis=(0.0, 0.0, 1.0))
    fixed = dataclasses.replace(env, workspace=ws, start=np.array([0.0, 0.0, 0.1]))
    with pytest.warns(
        EnvironmentWarning,
        match=r"the arm cannot reach wall 'lateral_bore' "
        r"\(0.0 % of probe paths",
    ):
        report = check_environment(fixed)
    assert report.walls["lateral_bore"] == 0.0 and report.walls["main_bore"] > 0.5
    with pytest.warns(EnvironmentWarning, match=r"x.toml: environment 'junction': the arm"):
        loads(dumps(fixed), source="x.toml")


def test_correct_environments_pass_silently() -> None:
    for env in (generic(), junction()):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            report = check_environment(env)
        assert min(report.walls.values()) >= MIN_REACH_FRACTION and not report.leaks()


def test_reach_report_is_seeded_and_adds_up() -> None:
    env = generic()
    a, b = reach_report(env, n_paths=500, seed=3), reach_report(env, n_paths=500, seed=3)
    assert a == b and a != reach_report(env, n_paths=500, seed=4)
    total = sum(a.walls.values()) + sum(a.construction.values()) + a.no_contact
    assert total == pytest.approx(1.0)
    # the sampling error of a fraction is binomial: 2000 paths agree with 8000 within 4 sigma
    big, small = reach_report(env, n_paths=8000, seed=1), reach_report(env, seed=2)
    for lab, f in big.walls.items():
        assert abs(small.walls[lab] - f) < 4 * np.sqrt(f * (1 - f) / 2000)


@pytest.mark.parametrize("n", [0, -1, 1.5, True, "10"])
def test_bad_path_counts(n) -> None:
    with pytest.raises(InvalidInputError, match="n_paths must be a positive integer"):
        reach_report(generic(), n_paths=n)
