"""The results store: one SQLite file (WAL mode), one row per case.

Each row holds the case's id and full config (JSON), its status (``'done'`` or ``'failed'``),
metrics and record (JSON), the error text of a failed case, timing, the package versions and
the git commit that produced it. Every write is one transaction keyed by the case id, so a sweep
killed at any moment leaves only whole rows and never two rows for one case. A ``manifest`` table
records the schema version; a ``studies`` table the config of every study run into the store.
Figures and reports read the store only.

Several runners may share a store. Before a case runs, its runner **claims** it: a row of the
``claims`` table with the runner's id (owner, host, pid) and a lease end, written in a
transaction that first checks that no other live runner holds the case and that its result row
is still the one the runner saw when its sweep began. The runner renews its leases while its
cases run and drops a claim in the transaction that stores the case's result. A claim whose
lease has run out — or, on the same host, whose owner process is gone — may be taken over.

Schema versions: ``1`` (no ``claims`` table) is migrated to ``2`` in place when opened; the
rows are untouched.
"""

from __future__ import annotations

import csv
import json
import os
import socket
import sqlite3
import time
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tactile_opt._io import atomic_open
from tactile_opt.errors import ConfigError
from tactile_opt.studies.plan import Case

__all__ = ["SCHEMA_VERSION", "Claim", "ResultStore", "StoredCase"]

#: Version of the table layout (stored in the manifest; a store of another version is refused,
#: except version 1, which is migrated).
SCHEMA_VERSION = "2"
#: Older versions migrated in place on opening (adding tables only).
_MIGRATABLE = ("1",)

_SCHEMA = """
CREATE TABLE IF NOT EXISTS manifest (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS studies (
    name TEXT PRIMARY KEY, config TEXT NOT NULL, updated_at TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS cases (
    id TEXT PRIMARY KEY,
    study TEXT NOT NULL,
    env TEXT NOT NULL,
    strategy TEXT NOT NULL,
    noise REAL NOT NULL,
    irregularity REAL NOT NULL,
    eccentricity REAL NOT NULL,
    trial INTEGER NOT NULL,
    seed INTEGER NOT NULL,
    config TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('done', 'failed')),
    metrics TEXT,
    record TEXT,
    error TEXT,
    started_at TEXT,
    finished_at TEXT,
    wall_s REAL,
    timing TEXT,
    host TEXT,
    pid INTEGER,
    versions TEXT,
    git_commit TEXT
);
CREATE INDEX IF NOT EXISTS cases_study ON cases (study, status);
CREATE TABLE IF NOT EXISTS claims (
    id TEXT PRIMARY KEY,
    study TEXT NOT NULL,
    owner TEXT NOT NULL,
    host TEXT NOT NULL,
    pid INTEGER NOT NULL,
    lease_until REAL NOT NULL,
    claimed_at REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS claims_owner ON claims (owner);
"""

#: What identifies the stored row of a case (``None``: no row): a row written by any other
#: runner differs from it in at least one of these.
RowMark = tuple[Any, ...] | None
_MARK_COLUMNS = "status, started_at, finished_at, host, pid"

#: Columns exported to CSV (metrics are flattened into ``metric.<name>`` columns).
_CSV_COLUMNS = (
    "id",
    "study",
    "env",
    "strategy",
    "noise",
    "irregularity",
    "eccentricity",
    "trial",
    "seed",
    "status",
    "error",
    "started_at",
    "finished_at",
    "wall_s",
    "git_commit",
)


@dataclass(frozen=True)
class Claim:
    """A runner's claim on a case.

    Parameters
    ----------
    case_id : str
        The claimed case.
    owner : str
        The runner holding it (unique per sweep).
    replaces : tuple or None
        The mark of the case's stored row when the runner's sweep began (``None``: no row); the
        runner stores its result only if the row is still this one.
    """

    case_id: str
    owner: str
    replaces: RowMark


@dataclass(frozen=True)
class StoredCase:
    """One row of the store, decoded.

    Parameters
    ----------
    case : Case
        The case (rebuilt from its stored config).
    status : {"done", "failed"}
    metrics : dict
        The case function's metrics (empty for a failed case).
    record : dict or None
        Extra per-run data (touch points, final map) when the case function gave it.
    error : str or None
        Error text of a failed case (a traceback).
    started_at, finished_at : str or None
        ISO 8601 UTC times.
    wall_s : float or None
        Wall time of the case [s].
    timing : dict
        Timing figures (compute times) [s].
    host : str or None
    pid : int or None
    versions : dict
        Package versions.
    git_commit : str or None
    """

    case: Case
    status: str
    metrics: dict[str, Any]
    record: dict[str, Any] | None
    error: str | None
    started_at: str | None
    finished_at: str | None
    wall_s: float | None
    timing: dict[str, Any]
    host: str | None
    pid: int | None
    versions: dict[str, Any]
    git_commit: str | None

    @property
    def id(self) -> str:
        """The case id."""
        return self.case.id


def _dumps(value: Any) -> str | None:
    return None if value is None else json.dumps(value, sort_keys=True, allow_nan=True)


class ResultStore:
    """A SQLite results store (open with ``ResultStore(path)``; use as a context manager).

    Parameters
    ----------
    path : str or Path
        The ``.sqlite`` file (created with its parent folder if missing).
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._conn = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
            self._conn.execute("PRAGMA journal_mode=WAL")
            self._conn.execute("PRAGMA synchronous=FULL")
            self._conn.executescript(_SCHEMA)
            version = self._conn.execute(
                "SELECT value FROM manifest WHERE key = 'schema_version'"
            ).fetchone()
        except sqlite3.DatabaseError as exc:
            raise ConfigError(f"store {self.path}: not a results store ({exc})") from None
        if version is None:
            with self._transaction():
                self._conn.execute(
                    "INSERT OR IGNORE INTO manifest VALUES ('schema_version', ?)",
                    (SCHEMA_VERSION,),
                )
                self._conn.execute(
                    "INSERT OR IGNORE INTO manifest VALUES ('format', 'tactile_opt results store')"
                )
        elif version[0] in _MIGRATABLE:  # the claims table was added above; rows untouched
            with self._transaction():
                self._conn.execute(
                    "UPDATE manifest SET value = ? WHERE key = 'schema_version'",
                    (SCHEMA_VERSION,),
                )
        elif version[0] != SCHEMA_VERSION:
            raise ConfigError(
                f"store {self.path}: schema version {version[0]}, this toolkit writes "
                f"{SCHEMA_VERSION}"
            )

    # -- plumbing -------------------------------------------------------------------------
    def _transaction(self) -> sqlite3.Connection:
        return _Transaction(self._conn)  # type: ignore[return-value]

    def close(self) -> None:
        """Close the connection."""
        self._conn.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def journal_mode(self) -> str:
        """SQLite journal mode (``"wal"``)."""
        return str(self._conn.execute("PRAGMA journal_mode").fetchone()[0])

    # -- writing --------------------------------------------------------------------------
    def put_study(self, name: str, config: Mapping[str, Any], updated_at: str) -> None:
        """Record (or update) the config of a study."""
        with self._transaction():
            self._conn.execute(
                "INSERT INTO studies VALUES (?, ?, ?) ON CONFLICT(name) DO UPDATE SET "
                "config = excluded.config, updated_at = excluded.updated_at",
                (name, _dumps(dict(config)), updated_at),
            )

    def put(
        self,
        case: Case,
        *,
        status: str,
        metrics: Mapping[str, Any] | None = None,
        record: Mapping[str, Any] | None = None,
        error: str | None = None,
        started_at: str | None = None,
        finished_at: str | None = None,
        wall_s: float | None = None,
        timing: Mapping[str, Any] | None = None,
        host: str | None = None,
        pid: int | None = None,
        versions: Mapping[str, Any] | None = None,
        git_commit: str | None = None,
        claim: Claim | None = None,
    ) -> bool:
        """Write the row of ``case`` in one transaction (replacing an earlier row of that id).

        With ``claim``, the row is written only if the stored row is still the one the claim
        replaces (no other runner stored this case meanwhile), and the claim is dropped in the
        same transaction.

        Returns
        -------
        bool
            Whether the row was written (always True without ``claim``).
        """
        if status not in ("done", "failed"):
            raise ConfigError(f"store: status must be 'done' or 'failed', got {status!r}")
        row = (
            case.id,
            case.study,
            case.env,
            case.strategy,
            case.noise,
            case.irregularity,
            case.eccentricity,
            case.trial,
            case.seed,
            _dumps(case.to_dict()),
            status,
            _dumps(dict(metrics or {})),
            _dumps(None if record is None else dict(record)),
            error,
            started_at,
            finished_at,
            wall_s,
            _dumps(dict(timing or {})),
            host,
            pid,
            _dumps(dict(versions or {})),
            git_commit,
        )
        marks = ", ".join("?" * len(row))
        with self._transaction():
            if claim is not None:
                if self._mark(case.id) != claim.replaces:
                    self._conn.execute(
                        "DELETE FROM claims WHERE id = ? AND owner = ?", (case.id, claim.owner)
                    )
                    return False
                self._conn.execute(
                    "DELETE FROM claims WHERE id = ? AND owner = ?", (case.id, claim.owner)
                )
            self._conn.execute(f"INSERT OR REPLACE INTO cases VALUES ({marks})", row)
        return True

    # -- claims ---------------------------------------------------------------------------
    def _mark(self, case_id: str) -> RowMark:
        row = self._conn.execute(
            f"SELECT {_MARK_COLUMNS} FROM cases WHERE id = ?", (case_id,)
        ).fetchone()
        return None if row is None else tuple(row)

    def marks(self, ids: list[str]) -> dict[str, RowMark]:
        """The row mark of each of ``ids`` (``None`` for a case without a row)."""
        out: dict[str, RowMark] = dict.fromkeys(ids)
        out.update({r[0]: tuple(r[1:]) for r in self._select(_MARK_COLUMNS, ids)})
        return out

    def _select(self, columns: str, ids: list[str]) -> Iterator[tuple[Any, ...]]:
        """Rows ``(id, *columns)`` of the cases among ``ids`` (queried 500 ids at a time)."""
        for i in range(0, len(ids), 500):
            chunk = ids[i : i + 500]
            marks = ", ".join("?" * len(chunk))
            yield from self._conn.execute(
                f"SELECT id, {columns} FROM cases WHERE id IN ({marks})", chunk
            ).fetchall()

    def claim(self, case: Case, claim: Claim, *, lease_s: float) -> str:
        """Try to claim ``case`` for ``claim.owner`` for ``lease_s`` seconds, in one transaction.

        Returns
        -------
        str
            ``"claimed"``; ``"held"`` (another runner holds a live claim on it); or
            ``"resolved"`` (its stored row is no longer the one ``claim`` replaces: another
            runner has stored it).
        """
        now = time.time()
        with self._transaction():
            if self._mark(case.id) != claim.replaces:
                return "resolved"
            held = self._conn.execute(
                "SELECT owner, host, pid, lease_until FROM claims WHERE id = ?", (case.id,)
            ).fetchone()
            if held is not None and held[0] != claim.owner and _alive(*held[1:]):
                return "held"
            self._conn.execute(
                "INSERT OR REPLACE INTO claims VALUES (?, ?, ?, ?, ?, ?, ?)",
                (case.id, case.study, claim.owner, _HOST, os.getpid(), now + lease_s, now),
            )
        return "claimed"

    def renew(self, owner: str, lease_s: float) -> int:
        """Extend every lease of ``owner`` to ``lease_s`` seconds from now; the number renewed."""
        with self._transaction():
            cur = self._conn.execute(
                "UPDATE claims SET lease_until = ? WHERE owner = ?", (time.time() + lease_s, owner)
            )
        return int(cur.rowcount)

    def release(self, owner: str, ids: Iterable[str] | None = None) -> None:
        """Drop the claims of ``owner`` (all of them, or those on ``ids``)."""
        with self._transaction():
            if ids is None:
                self._conn.execute("DELETE FROM claims WHERE owner = ?", (owner,))
            else:
                self._conn.executemany(
                    "DELETE FROM claims WHERE id = ? AND owner = ?", [(i, owner) for i in ids]
                )

    def claims(self, study: str | None = None) -> dict[str, tuple[str, float]]:
        """Owner and lease end (Unix time [s]) by case id, of every claim (of a study)."""
        sql, args = ("", []) if study is None else (" WHERE study = ?", [study])
        rows = self._conn.execute(f"SELECT id, owner, lease_until FROM claims{sql}", args)
        return {r[0]: (r[1], r[2]) for r in rows.fetchall()}

    # -- reading --------------------------------------------------------------------------
    def study_config(self, name: str) -> dict[str, Any] | None:
        """The stored config of study ``name`` (None if never run here)."""
        row = self._conn.execute("SELECT config FROM studies WHERE name = ?", (name,)).fetchone()
        return None if row is None else json.loads(row[0])

    def studies(self) -> list[str]:
        """Names of the studies with rows in the store."""
        rows = self._conn.execute("SELECT DISTINCT study FROM cases ORDER BY study").fetchall()
        return [r[0] for r in rows]

    def count(self, study: str | None = None, status: str | None = None) -> int:
        """Number of rows (of a study, of a status)."""
        sql, args = self._where(study, status)
        return int(self._conn.execute(f"SELECT COUNT(*) FROM cases{sql}", args).fetchone()[0])

    def statuses(self, study: str | None = None) -> dict[str, str]:
        """Status by case id."""
        sql, args = self._where(study, None)
        rows = self._conn.execute(f"SELECT id, status FROM cases{sql}", args).fetchall()
        return dict(rows)

    def stored_configs(self, ids: list[str]) -> dict[str, dict[str, Any]]:
        """Stored case config by id, for those of ``ids`` present."""
        return {k: json.loads(v) for k, v in self._select("config", ids)}

    def rows(
        self, study: str | None = None, status: str | None = None, *, with_record: bool = False
    ) -> list[StoredCase]:
        """Decoded rows in id order."""
        return list(self.iter_rows(study, status, with_record=with_record))

    def iter_rows(
        self,
        study: str | None = None,
        status: str | None = None,
        *,
        with_record: bool = False,
        case_id: str | None = None,
    ) -> Iterator[StoredCase]:
        """Decoded rows in id order (lazily)."""
        sql, args = self._where(study, status, case_id)
        record = "record" if with_record else "NULL"
        cur = self._conn.execute(
            f"SELECT config, status, metrics, {record}, error, started_at, finished_at, wall_s, "
            f"timing, host, pid, versions, git_commit FROM cases{sql} ORDER BY id",
            args,
        )
        for row in cur:
            yield StoredCase(
                case=Case.from_dict(json.loads(row[0])),
                status=row[1],
                metrics=json.loads(row[2]) if row[2] else {},
                record=json.loads(row[3]) if row[3] else None,
                error=row[4],
                started_at=row[5],
                finished_at=row[6],
                wall_s=row[7],
                timing=json.loads(row[8]) if row[8] else {},
                host=row[9],
                pid=row[10],
                versions=json.loads(row[11]) if row[11] else {},
                git_commit=row[12],
            )

    def get(self, case_id: str, *, with_record: bool = True) -> StoredCase | None:
        """The row of one case (None if absent)."""
        return next(self.iter_rows(with_record=with_record, case_id=case_id), None)

    @staticmethod
    def _where(
        study: str | None, status: str | None, case_id: str | None = None
    ) -> tuple[str, list[Any]]:
        clauses, args = [], []
        if case_id is not None:
            clauses.append("id = ?")
            args.append(case_id)
        if study is not None:
            clauses.append("study = ?")
            args.append(study)
        if status is not None:
            clauses.append("status = ?")
            args.append(status)
        return (" WHERE " + " AND ".join(clauses) if clauses else ""), args

    # -- export ---------------------------------------------------------------------------
    def _flat(self, study: str | None) -> tuple[list[str], list[list[Any]]]:
        """Column names and rows of the export: the case columns, then every scalar metric as
        a ``metric.NAME`` column (None where a row lacks it)."""
        rows = self.rows(study)
        names: list[str] = []
        for r in rows:
            for k, v in r.metrics.items():
                if not isinstance(v, dict | list) and f"metric.{k}" not in names:
                    names.append(f"metric.{k}")
        table = []
        for r in rows:
            c = r.case
            base = [
                c.id, c.study, c.env, c.strategy, c.noise, c.irregularity, c.eccentricity,
                c.trial, c.seed, r.status, r.error, r.started_at, r.finished_at, r.wall_s,
                r.git_commit,
            ]  # fmt: skip
            table.append([*base, *(r.metrics.get(n[7:]) for n in names)])
        return [*_CSV_COLUMNS, *names], table

    def export_csv(self, path: str | Path, study: str | None = None) -> Path:
        """Write the rows (scalar metrics flattened to ``metric.NAME`` columns) to a CSV file
        (atomically)."""
        columns, table = self._flat(study)
        out = Path(path)
        with atomic_open(out, "w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(columns)
            for row in table:
                writer.writerow(["" if v is None else v for v in row])
        return out

    def to_dataframe(self, study: str | None = None) -> Any:
        """The rows as a :class:`pandas.DataFrame`, one row per case in id order, with the
        columns of :meth:`export_csv` (``metric.NAME`` columns hold NaN/None where a case has
        no such metric); ``df.to_parquet(...)`` writes it to Parquet (with pyarrow)."""
        import pandas as pd

        columns, table = self._flat(study)
        return pd.DataFrame(table, columns=columns)


class _Transaction:
    """``BEGIN IMMEDIATE`` … ``COMMIT`` (``ROLLBACK`` on error) on an autocommit connection."""

    def __init__(self, conn: sqlite3.Connection) -> None:
        self.conn = conn

    def __enter__(self) -> sqlite3.Connection:
        self.conn.execute("BEGIN IMMEDIATE")
        return self.conn

    def __exit__(self, exc_type: object, *rest: object) -> None:
        self.conn.execute("ROLLBACK" if exc_type is not None else "COMMIT")


_HOST = socket.gethostname()


def _alive(host: str, pid: int, lease_until: float) -> bool:
    """Whether a claim still binds: its lease has not run out and, on this host, its owner
    process still exists (a killed runner's claims are taken over at once here, elsewhere when
    the lease ends)."""
    if time.time() >= lease_until:
        return False
    if host != _HOST or pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by another user
        return True
    return True
