"""The registry of primitive kinds: names to :class:`~tactile_opt.kinds.base.PrimitiveKind`.

The registration is :data:`KIND_MODULES`: one module name per kind, each module under
``tactile_opt.kinds`` defining ``KIND``. Lookups of unknown names raise
:class:`~tactile_opt.errors.UnknownNameError` listing the valid ones.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping

from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.geometry.primitive import Primitive
from tactile_opt.kinds.base import PrimitiveKind

__all__ = ["KINDS", "KIND_MODULES", "kind_of", "lookup"]

#: The registration: one module per kind (``tactile_opt.kinds.<name>`` defines ``KIND``).
KIND_MODULES = ("plane", "sphere", "cylinder", "cone", "torus", "elliptic_cylinder")


class _Registry(Mapping[str, PrimitiveKind]):
    """Read-only mapping of kind names to kind objects, in registration order."""

    def __init__(self, modules: tuple[str, ...]) -> None:
        kinds = {}
        for module in modules:
            kind = importlib.import_module(f"tactile_opt.kinds.{module}").KIND
            if kind.name in kinds or kind.primitive_type.kind != kind.name:
                raise RuntimeError(f"bad kind registration {module!r}: {kind!r}")
            kinds[kind.name] = kind
        self._kinds = kinds

    def __getitem__(self, name: str) -> PrimitiveKind:
        return self._kinds[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._kinds)

    def __len__(self) -> int:
        return len(self._kinds)

    def __repr__(self) -> str:
        return f"KINDS({', '.join(self._kinds)})"


#: Every registered kind by name.
KINDS: Mapping[str, PrimitiveKind] = _Registry(KIND_MODULES)


def lookup(name: object, what: str = "primitive kind") -> PrimitiveKind:
    """The kind registered as ``name``.

    Raises
    ------
    UnknownNameError
        ``name`` is not registered (``what`` names the role in the message, e.g.
        ``"fit kind"``; the message lists the valid names).
    """
    try:
        return KINDS[name]  # type: ignore[index]
    except (KeyError, TypeError):
        raise UnknownNameError(what, name, KINDS) from None


def kind_of(primitive: object) -> PrimitiveKind:
    """The kind of a primitive value (raises InvalidInputError for anything else)."""
    if not isinstance(primitive, Primitive):
        raise InvalidInputError(f"expected a Primitive, got {type(primitive).__name__}")
    return lookup(primitive.kind)
