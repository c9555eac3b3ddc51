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
        assert (sa.section is None) == (sb.section is None)
        if sa.section is not None:
            assert sa.section.keys(sa.primitive) == pytest.approx(sb.section.keys(sb.primitive))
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
BODY_RADIUS = "radius = 0.115\nstart = 0.0"


def _sub(old: str, new: str, text: str = GOOD) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("name = ", r"<string>: syntax: Invalid value \(at end of document\)"),
        ('name = "x"\n[workspace\n', r"<string>: syntax: .*\(at line 2, column 11\)"),
        (_sub('name = "generic"\n', ""), r"top level: missing key 'name'"),
        ("colour = 3\n" + GOOD, r"top level: unknown key\(s\) \['colour'\]"),
        (
            _sub('kind = "sphere"', 'kind = "sphear"'),
            r"surface\[1\] 'cap'.kind: unknown kind 'sphear'; valid: plane, sphere",
        ),
        (
            _sub("radius = 0.115\nwall", "radius = -0.115\nwall"),
            r"surface\[1\] 'cap'.radius: Sphere radius must be finite and > 0",
        ),
        (
            _sub("center = [0.0, 0.0, 0.0]\n", ""),
            r"surface\[1\] 'cap': missing key\(s\) \['center'\] for a sphere",
        ),
        (
            _sub('free_space = "(body & top) | cap"', 'free_space = "(body & top"'),
            r"environment: environment 'generic': free_space: expected '\)'",
        ),
        (_sub("stroke = 0.0", "stroke = -1.0"), r"workspace: Workspace stroke must be"),
        (_sub("wall = true", "wall = 1"), r"surface\[0\] 'body'.wall: must be true or false"),
        (
            GOOD + '\n[[surface]]\nlabel = "x"\nkind = "plane"\npoint = [0.0, 0.0, 0.0]\n'
            "normal = [0.0, 0.0, 1.0]\n[surface.irregular]\nfraction = 0.01\n",
            r"surface\[3\] 'x'.irregular: an irregular plane needs an explicit reference_size",
        ),
    ],
)
def test_malformed_files_give_located_errors(text: str, message: str) -> None:
    with pytest.raises(EnvironmentFileError, match=message):
        loads(text)


NESTED = "(" * 5000 + "body" + ")" * 5000
# issue 18's environment-file classes: each one a typed error naming the key, never a
# coercion, an overflow at the first probe, a RecursionError or a UnicodeDecodeError
BAD_FILES = [
    (
        "string radius",
        _sub(BODY_RADIUS, 'radius = "0.115"\nstart = 0.0'),
        r"surface\[0\] 'body'.radius: must be a number, got a string \('0.115'\)",
    ),
    (
        "boolean radius",
        _sub(BODY_RADIUS, "radius = true\nstart = 0.0"),
        r"surface\[0\] 'body'.radius: must be a number, got a boolean \(True\)",
    ),
    (
        "huge radius",
        _sub(BODY_RADIUS, "radius = 1e300\nstart = 0.0"),
        r"surface\[0\] 'body'.radius: must be within ±100000, got 1e\+300",
    ),
    (
        "huge integer",
        _sub(BODY_RADIUS, "radius = 1000000000\nstart = 0.0"),
        r"'body'.radius: must be within ±100000, got 1000000000",
    ),
    (
        "nan radius",
        _sub(BODY_RADIUS, "radius = nan\nstart = 0.0"),
        r"surface\[0\] 'body'.radius: must be finite, got nan",
    ),
    (
        "huge axis",
        _sub("\naxis = [0.0, 0.0, 1.0]", "\naxis = [0.0, 0.0, 1e300]"),
        r"surface\[0\] 'body'.axis\[2\]: must be within ±100000",
    ),
    (
        "string in a vector",
        _sub("\naxis = [0.0, 0.0, 1.0]", '\naxis = [0.0, "0", 1.0]'),
        r"surface\[0\] 'body'.axis\[1\]: must be a number, got a string",
    ),
    (
        "vector too short",
        _sub("\naxis = [0.0, 0.0, 1.0]", "\naxis = [0.0, 1.0]"),
        r"surface\[0\] 'body'.axis: Cylinder axis must have shape \(3,\)",
    ),
    (
        "scalar for a vector",
        _sub("start = [0.0, 0.0, 0.04999999999999999]", "start = 0.05"),
        r"top level.start: must be an array of numbers, got float",
    ),
    (
        "string section",
        _sub(BODY_RADIUS, 'radius = 0.115\nstart = "0"'),
        r"surface\[0\] 'body'.start: must be a number, got a string",
    ),
    (
        "string stroke",
        _sub("stroke = 0.0", 'stroke = "0.0"'),
        r"workspace.stroke: must be a number, got a string",
    ),
    (
        "boolean link",
        _sub("link_lengths = [0.2032, 0.1524]", "link_lengths = [true, 0.1524]"),
        r"workspace.link_lengths\[0\]: must be a number, got a boolean",
    ),
    (
        "string label",
        _sub('label = "body"', "label = 7"),
        r"surface\[0\].label: must be a string, got int",
    ),
    (
        "non-string name",
        _sub('name = "generic"', "name = 3"),
        r"top level.name: must be a string, got int",
    ),
    (
        "non-string free space",
        _sub('free_space = "(body & top) | cap"', "free_space = 3"),
        r"top level.free_space: must be a string, got int",
    ),
    (
        "float seed",
        GOOD.replace(
            'wall = true\n\n[[surface]]\nlabel = "cap"',
            "wall = true\n[surface.irregular]\nfraction = 0.01\nseed = 1.5"
            '\n\n[[surface]]\nlabel = "cap"',
            1,
        ),
        r"surface\[0\] 'body'.irregular.seed: must be an integer, got float",
    ),
    (
        "5000 parentheses",
        _sub('free_space = "(body & top) | cap"', f'free_space = "{NESTED} | (top & cap)"'),
        r"free_space: expression nests deeper than 100 levels \('\(' or '~'\) at column 101",
    ),
    (
        "500 complements",
        _sub(
            'free_space = "(body & top) | cap"', 'free_space = "' + "~" * 500 + 'body | top | cap"'
        ),
        r"free_space: expression nests deeper than 100 levels",
    ),
    (
        "surface not a table",
        GOOD.split("[[surface]]")[0].replace("[workspace]", "surface = 3\n[workspace]"),
        r"surface: must be an array of tables \(\[\[surface\]\]\)",
    ),
    (
        "angle range on a cylinder",
        _sub(BODY_RADIUS, "radius = 0.115\nangle_range = [0.0, 1.0]"),
        r"surface\[0\] 'body': angle_range and reference are for tori, not a cylinder",
    ),
    (
        "end before start",
        _sub(BODY_RADIUS, "radius = 0.115\nstart = 0.3\nend = 0.1"),
        r"surface\[0\] 'body': section start 0.3 must be < end 0.1",
    ),
    (
        "section cut label taken",
        _sub("(body & top) | cap", "(body & top) | cap | body__start")
        + '\n[[surface]]\nlabel = "body__start"\nkind = "plane"\n'
        "point = [0.0, 0.0, -1.0]\nnormal = [0.0, 0.0, -1.0]\nwall = false\n",
        r"labels \['body__start'\] are taken by section cuts",
    ),
]


@pytest.mark.parametrize(("case", "text", "message"), BAD_FILES, ids=[c[0] for c in BAD_FILES])
def test_bad_environment_files_name_the_key(case: str, text: str, message: str) -> None:
    with pytest.raises(EnvironmentFileError, match=message):
        loads(text, check=False)


def test_non_utf8_and_non_text_files(tmp_path: Path) -> None:
    path = tmp_path / "latin1.toml"
    path.write_bytes(GOOD.replace("Generic", "G\xe9n\xe9ric").encode("latin-1"))
    with pytest.raises(
        EnvironmentFileError, match=r"latin1.toml: file: is not UTF-8 text \(byte 0xe9"
    ):
        load(path)
    with pytest.raises(EnvironmentFileError, match=r"file: must be TOML text, got bytes"):
        loads(GOOD.encode())
    with pytest.raises(EnvironmentFileError, match=r"file: cannot read"):
        load(tmp_path)  # a directory
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + GOOD.encode())
    assert load(bom).name == "generic"


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(EnvironmentFileError, match="nope.toml: file: cannot read"):
        load(tmp_path / "nope.toml")
