"""A tiny language for CSG trees over labelled primitives (pure Python).

Grammar (``|`` binds loosest; ``&`` and ``-`` bind tighter, left-associative; ``~`` tightest)::

    expr   := term ('|' term)*
    term   := factor (('&' | '-') factor)*
    factor := '~' factor | '(' expr ')' | LABEL

``a | b`` is the union, ``a & b`` the intersection, ``a - b`` the difference and ``~a`` the
complement of the solids of the labelled primitives. Example: the oil-well junction's free
space is ``main_bore | lateral_bore`` (the lateral bore a section starting at the kick-off).
Parentheses and complements nest at most :data:`MAX_DEPTH` levels deep.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from tactile_opt.errors import ConfigError

__all__ = ["MAX_DEPTH", "Node", "parse_expression", "polarities", "to_expression"]

#: Deepest nesting of parentheses and complements accepted (a guard against recursion limits).
MAX_DEPTH = 100

_TOKEN = re.compile(r"\s*(?:(?P<name>[A-Za-z_][A-Za-z0-9_]*)|(?P<op>[|&\-~()]))")


@dataclass(frozen=True)
class Node:
    """A node of the expression tree: ``op`` in {"leaf", "union", "intersection",
    "difference", "complement"}; ``label`` for leaves, ``children`` otherwise."""

    op: str
    label: str | None = None
    children: tuple[Node, ...] = ()


def _tokenize(text: str) -> list[tuple[str, str, int]]:
    tokens: list[tuple[str, str, int]] = []
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if m is None:
            col = pos + len(text[pos:]) - len(text[pos:].lstrip()) + 1
            raise ConfigError(f"unexpected character {text[col - 1]!r} at column {col}")
        kind = "name" if m.group("name") else "op"
        start = m.start(kind) + 1
        tokens.append((kind, m.group(kind), start))
        pos = m.end()
    return tokens


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens = _tokenize(text)
        self.i = 0
        self.depth = 0

    def _peek(self) -> tuple[str, str, int] | None:
        return self.tokens[self.i] if self.i < len(self.tokens) else None

    def _fail(self, what: str) -> ConfigError:
        tok = self._peek()
        where = f"at column {tok[2]}" if tok else "at the end"
        found = repr(tok[1]) if tok else "nothing"
        return ConfigError(f"expected {what} {where}, found {found}")

    def parse(self) -> Node:
        if not self.tokens:
            raise ConfigError("empty CSG expression")
        node = self._expr()
        if self._peek() is not None:
            raise self._fail("an operator")
        return node

    def _expr(self) -> Node:
        parts = [self._term()]
        while (tok := self._peek()) and tok[1] == "|":
            self.i += 1
            parts.append(self._term())
        return parts[0] if len(parts) == 1 else Node("union", children=tuple(parts))

    def _term(self) -> Node:
        node = self._factor()
        while (tok := self._peek()) and tok[1] in "&-":
            self.i += 1
            rhs = self._factor()
            if tok[1] == "&":
                kids = (*node.children, rhs) if node.op == "intersection" else (node, rhs)
                node = Node("intersection", children=kids)
            else:
                node = Node("difference", children=(node, rhs))
        return node

    def _nest(self, tok: tuple[str, str, int]) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ConfigError(
                f"expression nests deeper than {MAX_DEPTH} levels ('(' or '~') at column {tok[2]}"
            )

    def _factor(self) -> Node:
        tok = self._peek()
        if tok is None:
            raise self._fail("a label, '~' or '('")
        if tok[1] == "~":
            self.i += 1
            self._nest(tok)
            node = Node("complement", children=(self._factor(),))
            self.depth -= 1
            return node
        if tok[1] == "(":
            self.i += 1
            self._nest(tok)
            node = self._expr()
            close = self._peek()
            if close is None or close[1] != ")":
                raise self._fail("')'")
            self.i += 1
            self.depth -= 1
            return node
        if tok[0] == "name":
            self.i += 1
            return Node("leaf", label=tok[1])
        raise self._fail("a label, '~' or '('")


def parse_expression(text: str) -> Node:
    """Parse a CSG expression into a :class:`Node` tree.

    Raises
    ------
    ConfigError
        With the column of the offending token.
    """
    if not isinstance(text, str):
        raise ConfigError(f"CSG expression must be a string, got {type(text).__name__}")
    return _Parser(text).parse()


def leaf_labels(node: Node) -> list[str]:
    """Labels of the leaves in depth-first order (repeats kept)."""
    if node.op == "leaf":
        return [node.label]  # type: ignore[list-item]
    return [lab for child in node.children for lab in leaf_labels(child)]


def polarities(node: Node, sign: int = 1) -> dict[str, int]:
    """For each label, +1 if growing its solid can only grow the whole solid, -1 if it can only
    shrink it (it sits under an odd number of complements / difference right-hand sides).

    Raises
    ------
    ConfigError
        If a label appears with both polarities (erosion would then be ill-defined).
    """
    out: dict[str, int] = {}

    def walk(n: Node, s: int) -> None:
        if n.op == "leaf":
            prev = out.setdefault(n.label, s)  # type: ignore[arg-type]
            if prev != s:
                raise ConfigError(f"label {n.label!r} appears with both polarities")
            return
        if n.op == "complement":
            walk(n.children[0], -s)
        elif n.op == "difference":
            walk(n.children[0], s)
            walk(n.children[1], -s)
        else:
            for c in n.children:
                walk(c, s)

    walk(node, sign)
    return out


def to_expression(node: Node) -> str:
    """Render a tree back to text (fully parenthesised where needed)."""
    if node.op == "leaf":
        return node.label  # type: ignore[return-value]
    if node.op == "complement":
        inner = to_expression(node.children[0])
        return f"~{inner}" if node.children[0].op == "leaf" else f"~({inner})"
    sym = {"union": " | ", "intersection": " & ", "difference": " - "}[node.op]
    parts = []
    for c in node.children:
        s = to_expression(c)
        parts.append(s if c.op in ("leaf", "complement") else f"({s})")
    return sym.join(parts)
