"""Exports of the results store to files other tools read: Parquet (and CSV, which
:meth:`~tactile_opt.studies.store.ResultStore.export_csv` writes)."""

from __future__ import annotations

from pathlib import Path

from tactile_opt._io import atomic_path
from tactile_opt.errors import MissingExtraError
from tactile_opt.studies.store import ResultStore

__all__ = ["export_parquet"]


def export_parquet(store: ResultStore, path: str | Path, study: str | None = None) -> Path:
    """Write the store's rows (:meth:`ResultStore.to_dataframe`, one study or all) to a
    Parquet file at ``path``, atomically; returns the path.

    Raises
    ------
    MissingExtraError
        If pyarrow is not installed (``pip install 'tactile_opt[parquet]'``).
    """
    try:
        import pyarrow  # noqa: F401
    except ImportError as exc:  # pragma: no cover - the dev install has pyarrow
        raise MissingExtraError(
            "Parquet export needs pyarrow: pip install 'tactile_opt[parquet]'"
        ) from exc
    frame = store.to_dataframe(study)
    out = Path(path)
    with atomic_path(out) as tmp:
        frame.to_parquet(tmp, engine="pyarrow", index=False)
    return out
