"""Benchmark scripts loaded as modules, for tests of their tables on synthetic rows."""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.fixture(scope="session")
def load_benchmark() -> Callable[[str], ModuleType]:
    """``load_benchmark("bench_fittings")``: ``benchmarks/bench_fittings.py`` as a module (its
    siblings such as ``_run_tables`` on the path only while it is imported)."""

    def load(name: str) -> ModuleType:
        with pytest.MonkeyPatch.context() as mp:
            mp.syspath_prepend(str(BENCHMARKS))
            spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
            assert spec is not None and spec.loader is not None
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
        return module

    return load
