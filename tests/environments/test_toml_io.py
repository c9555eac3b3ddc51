"""Environment files: round trips, the shipped sims/*.toml, and located errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tactile_opt.environments import ENVIRONMENTS, dumps, get, load, loads
from tactile_opt.errors import EnvironmentFileError

SIMS = Path(__file__).resolve().parents[2] / "sims"


def assert_same(a, b) -> None:
    assert a.name == b.name and a.free_space == b.free_space and a.labels == b.labels
    for sa, sb in zip(a.surfaces, b.surfaces, strict=True):
        assert sa.primitive == sb.primitive and sa.wall == sb.wall and sa.irregular == sb.irregular
    np.testing.assert_array_equal(a.start, b.start)
    assert a.workspace.stroke == b.workspace.stroke
    np.testing.assert_array_equal(a.workspace.shoulder, b.workspace.shoulder)


@pytest.mark.parametrize("name", sorted(ENVIRONMENTS))
def test_round_trip(name: str) -> None:
    env = get(name)
    assert_same(loads(dumps(env)), env)


def test_round_trip_with_irregular_and_elliptic_walls() -> None:
    env = get("junction").with_irregular_walls(0.01, seed=3).with_elliptic_bore("main_bore", 0.4)
    back = loads(dumps(env))
    assert_same(back, env)
    o = np.repeat(env.start[None], 50, 0)
    d = np.random.default_rng(0).normal(size=(50, 3))
    np.testing.assert_array_equal(back.cast_rays(o, d).t, env.cast_rays(o, d).t)


@pytest.mark.parametrize("name", sorted(ENVIRONMENTS))
def test_shipped_sims_files_match_the_builtins(name: str) -> None:
    path = SIMS / f"{name}.toml"
    assert path.exists(), f"regenerate with: tactile-opt env export {name} -o {path}"
    assert_same(load(path), get(name))


GOOD = dumps(get("generic"))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("name = ", r"<string>: syntax: Invalid value \(at end of document\)"),
        ('name = "x"\n[workspace\n', r"<string>: syntax: .*\(at line 2, column 11\)"),
        (GOOD.replace('name = "generic"\n', ""), r"top level: missing key 'name'"),
        ("colour = 3\n" + GOOD, r"top level: unknown key\(s\) \['colour'\]"),
        (
            GOOD.replace('kind = "sphere"', 'kind = "sphear"'),
            r"surface\[1\] 'cap'.kind: unknown kind 'sphear'; valid: plane, sphere",
        ),
        (
            GOOD.replace(
                'radius = 0.115\nwall = true\n\n[[surface]]\nlabel = "top"',
                'radius = -0.115\nwall = true\n\n[[surface]]\nlabel = "top"',
                1,
            ),
            r"surface\[1\] 'cap': Sphere radius must be finite and > 0",
        ),
        (
            GOOD.replace("center = [0.0, 0.0, 0.0]\n", "", 1),
            r"surface\[1\] 'cap': missing key\(s\) \['center'\] for a sphere",
        ),
        (
            GOOD.replace(
                'free_space = "(body & equator & top) | cap"', 'free_space = "(body & top"'
            ),
            r"environment: environment 'generic': free_space: expected '\)'",
        ),
        (GOOD.replace("stroke = 0.0", "stroke = -1.0"), r"workspace: Workspace stroke must be"),
        (
            GOOD.replace("wall = true", "wall = 1", 1),
            r"surface\[0\] 'body'.wall: must be true or false",
        ),
        (
            GOOD + '\n[[surface]]\nlabel = "x"\nkind = "plane"\npoint = [0.0, 0.0, 0.0]\n'
            "normal = [0.0, 0.0, 1.0]\n[surface.irregular]\nfraction = 0.01\n",
            r"surface\[4\] 'x'.irregular: an irregular plane needs an explicit reference_size",
        ),
    ],
)
def test_malformed_files_give_located_errors(text: str, message: str) -> None:
    with pytest.raises(EnvironmentFileError, match=message):
        loads(text)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(EnvironmentFileError, match="nope.toml: file: cannot read"):
        load(tmp_path / "nope.toml")
