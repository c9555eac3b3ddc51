"""Atomic writes: a writer that fails or is killed before the rename leaves the old file (or no
file), never an empty or partial one, and no temporary file at the destination's name."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tactile_opt import _io
from tactile_opt.errors import InvalidInputError

ROOT = Path(__file__).resolve().parents[1]


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".tmp" in p.name)


def test_write_text_creates_folders_and_keeps_the_umask_mode(tmp_path: Path) -> None:
    out = _io.write_text(tmp_path / "a" / "b" / "note.md", "hello ✓")
    assert out.read_text(encoding="utf-8") == "hello ✓"
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask
    assert _leftovers(out.parent) == []


def test_a_failed_rename_leaves_the_old_file(tmp_path: Path, monkeypatch) -> None:
    target = tmp_path / "table.md"
    target.write_text("old contents\n")

    def killed(*args: object) -> None:
        raise KeyboardInterrupt  # what a Ctrl-C between the write and the rename raises

    monkeypatch.setattr(_io.os, "replace", killed)
    for write in (lambda: _io.write_text(target, "new " * 10_000),
                  lambda: _io.write_bytes(target, b"\0" * 10_000)):  # fmt: skip
        with pytest.raises(KeyboardInterrupt):
            write()
        assert target.read_text() == "old contents\n"
    assert _leftovers(tmp_path) == []


def test_a_failed_write_leaves_no_file(tmp_path: Path) -> None:
    target = tmp_path / "fig.png"
    with pytest.raises(RuntimeError, match="writer broke"), _io.atomic_path(target) as tmp:
        tmp.write_bytes(b"half a PNG")
        raise RuntimeError("writer broke")
    assert not target.exists()
    assert _leftovers(tmp_path) == []


def test_the_temporary_file_keeps_the_suffix(tmp_path: Path) -> None:
    with _io.atomic_path(tmp_path / "x.parquet") as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".parquet" and tmp.name.startswith(".")
        tmp.write_bytes(b"1")
    assert (tmp_path / "x.parquet").read_bytes() == b"1"


@pytest.mark.parametrize("mode", ["a", "r", "w+", "x"])
def test_atomic_open_writes_whole_files_only(tmp_path: Path, mode: str) -> None:
    with pytest.raises(InvalidInputError, match="writes whole files"), _io.atomic_open(
        tmp_path / "f", mode
    ):
        pass


_KILLED_WRITER = """
import sys, time
from tactile_opt import _io
with _io.atomic_open(sys.argv[1], "w") as fh:
    fh.write("partial " * 1000)
    fh.flush()
    print("writing", flush=True)
    time.sleep(60)
    fh.write("end")
"""


@pytest.mark.parametrize("existed", [True, False])
def test_sigkill_mid_write_leaves_the_old_file_or_none(tmp_path: Path, existed: bool) -> None:
    target = tmp_path / "results.md"
    if existed:
        target.write_text("old\n")
    proc = subprocess.Popen([sys.executable, "-c", _KILLED_WRITER, str(target)],
                            stdout=subprocess.PIPE, text=True, cwd=ROOT,
                            env=dict(os.environ, PYTHONPATH=str(ROOT)))  # fmt: skip
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "writing"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    if existed:
        assert target.read_text() == "old\n"
    else:
        assert not target.exists()
    # the killed writer's temporary file stays, hidden and never under the destination's name
    assert all(name.startswith(".results.md.") for name in _leftovers(tmp_path))
