"""The arm's reachable workspace, re-exported: it is part of an environment's definition and
lives in :mod:`tactile_opt.environments.workspace` (so that ``environments`` never imports
``probing``, and ``probing`` sits above it)."""

from tactile_opt.environments.workspace import LINK_LENGTHS, Workspace

__all__ = ["LINK_LENGTHS", "Workspace"]
