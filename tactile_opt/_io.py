"""Atomic file writes: every file the toolkit writes goes through this module.

A writer writes to a temporary file in the destination's folder, which is flushed to disk and
then renamed onto the destination with :func:`os.replace` (atomic on POSIX and Windows when both
are on one file system). A process killed at any moment therefore leaves the destination either
as it was before (the old file, or no file) or complete, never empty or cut short; at worst a
hidden ``.NAME.XXXXXXXX.tmp…`` file stays behind in the folder (ignored by git).

>>> import tempfile, pathlib
>>> p = pathlib.Path(tempfile.mkdtemp()) / "note.txt"
>>> write_text(p, "hello").read_text()
'hello'
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from tactile_opt.errors import InvalidInputError

__all__ = ["atomic_open", "atomic_path", "write_bytes", "write_text"]


def _reserve(target: Path) -> Path:
    """Create an empty, unique temporary file beside ``target`` (mode from the umask) and
    return its path; its name keeps ``target``'s suffix, so writers that choose a format by
    extension (matplotlib, pyarrow) still do."""
    for _ in range(100):
        tmp = target.with_name(f".{target.name}.{secrets.token_hex(4)}.tmp{target.suffix}")
        try:
            fd = os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666)
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(f"no free temporary name beside {target}")  # pragma: no cover


def _sync(path: Path) -> None:
    """Flush ``path``'s data (and, where the platform allows, its folder entry) to disk."""
    with open(path, "rb") as fh:
        os.fsync(fh.fileno())


def _sync_folder(folder: Path) -> None:
    if os.name != "posix":  # pragma: no cover
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], *, mkdir: bool = True) -> Iterator[Path]:
    """A temporary path to write in place of ``path``; renamed onto ``path`` on success.

    Parameters
    ----------
    path : str or PathLike
        The destination.
    mkdir : bool
        Create the destination's folder (with its parents) if missing.

    Yields
    ------
    Path
        A fresh, empty file beside ``path`` (same folder, same suffix). Write it by name, with
        any library; when the ``with`` block ends without an error it is flushed to disk and
        renamed onto ``path``. On an error it is removed and ``path`` is left untouched.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "a.txt"
    >>> with atomic_path(out) as tmp:
    ...     _ = tmp.write_text("done")
    >>> out.read_text()
    'done'
    """
    target = Path(path)
    if mkdir:
        target.parent.mkdir(parents=True, exist_ok=True)
    tmp = _reserve(target)
    try:
        yield tmp
        _sync(tmp)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    with contextlib.suppress(OSError):
        _sync_folder(target.parent)


@contextlib.contextmanager
def atomic_open(
    path: str | os.PathLike[str], mode: str = "w", **kwargs: Any
) -> Iterator[IO[Any]]:
    """:func:`open` for writing (``"w"``, ``"wb"``, ``"wt"``), atomically: the file appears at
    ``path`` complete when the ``with`` block ends, and not at all if it raises.

    Other keyword arguments (``encoding``, ``newline``) go to :func:`open`.
    """
    if mode not in ("w", "wt", "wb"):
        raise InvalidInputError(
            f"atomic_open writes whole files: mode 'w', 'wt' or 'wb', got {mode!r}"
        )
    if "b" not in mode:
        kwargs.setdefault("encoding", "utf-8")
    with atomic_path(path) as tmp, open(tmp, mode, **kwargs) as fh:
        yield fh


def write_text(path: str | os.PathLike[str], text: str, *, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (folders created); returns the path."""
    with atomic_open(path, "w", encoding=encoding) as fh:
        fh.write(text)
    return Path(path)


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (folders created); returns the path."""
    with atomic_open(path, "wb") as fh:
        fh.write(data)
    return Path(path)
