"""The shape of the package: module and function sizes, and no import cycle between modules.

Counting rules (the contract's limits, checked statically with :mod:`ast`, nothing imported):

* a module's size is its number of lines;
* a function's size is the lines from its ``def`` line to its last line, less the lines of its
  docstring (decorators are not counted; a nested function counts towards its parent too);
* the import graph has one node per module of ``tactile_opt`` (a package is its
  ``__init__``); an edge ``a -> b`` is an ``import`` or ``from ... import`` executed when ``a``
  is imported: at module level, in class bodies and in module-level ``if``/``try`` blocks, but
  not inside functions (lazy imports are allowed) nor under ``if TYPE_CHECKING:``. ``from
  pkg import name`` is an edge to the submodule ``pkg.name`` when it exists, else to ``pkg``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "tactile_opt"
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 80

def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()
TREES = {name: ast.parse(path.read_text(), filename=str(path)) for name, path in MODULES.items()}


def function_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines of ``node`` from its ``def`` line to its end, less its docstring's lines."""
    n = node.end_lineno - node.lineno + 1  # type: ignore[operator]
    first = node.body[0]
    if (
        isinstance(first, ast.Expr)
        and isinstance(first.value, ast.Constant)
        and isinstance(first.value.value, str)
    ):
        n -= first.end_lineno - first.lineno + 1  # type: ignore[operator]
    return n


def _offenders() -> set[str]:
    out = set()
    for name, path in MODULES.items():
        if len(path.read_text().splitlines()) > MAX_MODULE_LINES:
            out.add(name)
        for node in ast.walk(TREES[name]):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                if function_lines(node) > MAX_FUNCTION_LINES:
                    out.add(f"{name}:{node.name}")
    return out


def _resolve(name: str) -> str | None:
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"
    )


def import_edges(name: str) -> set[str]:
    """Modules of ``tactile_opt`` that importing module ``name`` imports (see the rules)."""
    is_pkg = MODULES[name].name == "__init__.py"
    package = name if is_pkg else name.rpartition(".")[0]
    deps: set[str | None] = set()
    stack: list[ast.AST] = list(TREES[name].body)
    while stack:
        node = stack.pop()
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            continue
        if isinstance(node, ast.If) and _is_type_checking(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, ast.Import):
            deps.update(_resolve(a.name) for a in node.names if a.name.startswith("tactile_opt"))
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([node.module] if node.module else []))
            if base.split(".")[0] == "tactile_opt":
                for a in node.names:
                    full = f"{base}.{a.name}"
                    deps.add(full if full in MODULES else _resolve(base))
        stack.extend(ast.iter_child_nodes(node))
    deps.discard(name)
    deps.discard(None)
    return deps  # type: ignore[return-value]


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    out: list[list[str]] = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


def test_no_module_or_function_over_the_limits() -> None:
    extra = sorted(_offenders())
    assert not extra, (
        f"over {MAX_MODULE_LINES} lines (module) or {MAX_FUNCTION_LINES} lines (function, "
        f"docstring excluded): {extra}"
    )



def test_no_import_cycle_between_modules() -> None:
    graph = {name: import_edges(name) for name in MODULES}
    assert import_cycles(graph) == []


def test_the_cycle_finder_finds_a_cycle() -> None:
    """The checker itself can fail: a two- and a three-module cycle are found, a chain is not."""
    graph = {"a": {"b"}, "b": {"a", "c"}, "c": {"d"}, "d": {"e"}, "e": {"c"}, "f": {"a"}}
    assert sorted(import_cycles(graph)) == [["a", "b"], ["c", "d", "e"]]
    assert import_cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("from tactile_opt.errors import TactileOptError", {"tactile_opt.errors"}),
        ("from tactile_opt import errors", {"tactile_opt.errors"}),
        ("import tactile_opt.sim.arm", {"tactile_opt.sim.arm"}),
        ("def f():\n    from tactile_opt import errors", set()),  # lazy: allowed
        ("if TYPE_CHECKING:\n    import tactile_opt.errors", set()),
        ("try:\n    from tactile_opt.errors import X\nexcept ImportError:\n    pass",
         {"tactile_opt.errors"}),
    ],
)
def test_import_edges_follow_the_rules(source: str, expected: set[str]) -> None:
    name = "tactile_opt.probe_module_for_the_test"
    MODULES[name] = ROOT / "probe_module_for_the_test.py"
    TREES[name] = ast.parse(source)
    try:
        assert import_edges(name) == expected
    finally:
        del MODULES[name], TREES[name]


def test_function_lines_exclude_the_docstring() -> None:
    node = ast.parse('def f():\n    """Doc.\n\n    More.\n    """\n    x = 1\n    return x\n')
    assert function_lines(node.body[0]) == 3  # type: ignore[arg-type]


def test_bare_pytest_runs_the_doctests() -> None:
    import tomllib

    cfg = tomllib.loads((ROOT.parent / "pyproject.toml").read_text())["tool"]["pytest"]
    opts = cfg["ini_options"]
    assert "tactile_opt" in opts["testpaths"]
    assert "--doctest-modules" in opts["addopts"]
    with_doctests = [n for n, p in MODULES.items() if ">>> " in p.read_text()]
    assert len(with_doctests) >= 9, with_doctests
