"""The CSG expression language: parsing, printing, polarities, located errors."""

from __future__ import annotations

import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tactile_opt.environments.expression import (
    Node,
    leaf_labels,
    parse_expression,
    polarities,
    to_expression,
)
from tactile_opt.errors import ConfigError


def L(name: str) -> Node:
    return Node("leaf", label=name)


@pytest.mark.parametrize(
    ("text", "tree"),
    [
        ("a", L("a")),
        ("a | b", Node("union", children=(L("a"), L("b")))),
        ("a & b & c", Node("intersection", children=(L("a"), L("b"), L("c")))),
        ("a - b", Node("difference", children=(L("a"), L("b")))),
        ("~a", Node("complement", children=(L("a"),))),
        (
            "a | b & c",
            Node("union", children=(L("a"), Node("intersection", children=(L("b"), L("c"))))),
        ),
        (
            "(a | b) & c",
            Node("intersection", children=(Node("union", children=(L("a"), L("b"))), L("c"))),
        ),
    ],
)
def test_parse_precedence(text: str, tree: Node) -> None:
    assert parse_expression(text) == tree


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty CSG expression"),
        ("a |", re.escape("expected a label, '~' or '(' at the end, found nothing")),
        ("(a | b", re.escape("expected ')' at the end, found nothing")),
        ("a b", "expected an operator at column 3, found 'b'"),
        ("a + b", "unexpected character '\\+' at column 3"),
        ("| a", "expected a label, '~' or '\\(' at column 1, found '\\|'"),
    ],
)
def test_parse_errors_are_located(text: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        parse_expression(text)


def test_polarity_flips_under_complement_and_difference() -> None:
    assert polarities(parse_expression("a - (b - ~c)")) == {"a": 1, "b": -1, "c": -1}
    with pytest.raises(ConfigError, match="both polarities"):
        polarities(parse_expression("a - a"))


labels = st.sampled_from(["a", "b", "c", "d"])
trees = st.recursive(
    labels.map(L),
    lambda kids: st.one_of(
        st.lists(kids, min_size=2, max_size=3).map(lambda k: Node("union", children=tuple(k))),
        st.tuples(kids, kids).map(lambda k: Node("difference", children=k)),
        kids.map(lambda k: Node("complement", children=(k,))),
    ),
    max_leaves=6,
)


@given(trees)
def test_print_parse_round_trip(tree: Node) -> None:
    again = parse_expression(to_expression(tree))
    assert to_expression(again) == to_expression(tree)
    assert leaf_labels(again) == leaf_labels(tree)
