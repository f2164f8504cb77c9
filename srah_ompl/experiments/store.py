"""The results database (SQLite): one row per trial per planner, written as trials finish."""

from __future__ import annotations

import json
import math
import os
import sqlite3
import time
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

from srah_ompl.base.files import open_nofollow, refuse_link
from srah_ompl.base.limits import MAX_NESTING, MAX_TEXT_BYTES, check_nesting, shown

__all__ = ["ResultStore", "StoreError", "TRIAL_COLUMNS", "SCHEMA", "BUSY_TIMEOUT_S"]

#: How long one statement waits for another connection's lock (e.g. `srah report` reading
#: while `srah run` writes) before SQLite reports "database is locked".
BUSY_TIMEOUT_S = 30.0
#: Writes that still find the database locked are retried this many times, with a doubling
#: pause (0.5 s, 1 s, 2 s, ...) between tries.
WRITE_RETRIES = 5
RETRY_PAUSE_S = 0.5


class StoreError(ValueError):
    """A results database that cannot be used: not SQLite, another schema, a folder in its
    place, unreadable, or locked by another program for too long. The message names the file."""

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (
    key TEXT PRIMARY KEY, value TEXT  -- e.g. quick = "1" after `srah reproduce --quick`
);
CREATE TABLE IF NOT EXISTS scenarios (
    scenario    TEXT PRIMARY KEY,  -- scenario name
    source      TEXT,              -- the file it was read from
    description TEXT,
    sweep_keys  TEXT               -- JSON list of the swept parameter names
);
CREATE TABLE IF NOT EXISTS points (
    scenario TEXT, point INTEGER,  -- one point of the scenario's sweep (0 without a sweep)
    params   TEXT,                 -- JSON: the swept values at this point, e.g. {"density": 0.1}
    spec     TEXT,                 -- JSON: world, dynamics, t_max and base seed
    PRIMARY KEY (scenario, point)
);
CREATE TABLE IF NOT EXISTS planners (
    scenario TEXT, point INTEGER, label TEXT,
    spec     TEXT,                 -- JSON: the planner entry (name and parameters)
    PRIMARY KEY (scenario, point, label)
);
CREATE TABLE IF NOT EXISTS trials (
    scenario TEXT, point INTEGER, label TEXT,
    planner  TEXT,                 -- registered planner name
    trial    INTEGER,              -- trial index i
    stream   INTEGER NOT NULL DEFAULT 0,  -- replication stream k (0: the unreplicated run)
    seed     INTEGER,              -- the trial's seed: base seed + i (stream k's events come
                                   -- from stream_seed(seed, k), its map from seed, or from
                                   -- the stream seed with independent_maps)
    success  INTEGER,              -- 1 when the goal was reached within t_max
    failure  TEXT,                 -- NULL, no_path_start, no_path_replan, blocked or timeout
    steps    INTEGER,              -- time steps taken
    distance REAL,                 -- distance travelled (cells; sqrt 2 per diagonal move)
    plan_time_ms  REAL,            -- summed over all plans, the first included
    replans  INTEGER,
    plans    INTEGER,              -- plan calls: 1 + replans, unless the trial ended early
    expanded INTEGER,              -- search nodes expanded, summed over plans
    risk_exposure REAL,            -- sum of phi over the cells occupied at t = 0..steps
    risk_integral REAL,            -- integral of phi along the executed path
    min_clearance REAL,            -- least distance from the path to a blocked cell (cap 5)
    path     TEXT,                 -- JSON list of [x, y] positions at t = 0..steps
    events   TEXT,                 -- JSON list of [t, row, col]: dynamic obstacles that appeared
    replan_steps TEXT,             -- JSON list of the steps at which the agent replanned
    PRIMARY KEY (scenario, point, label, stream, trial)
);
"""

TRIAL_COLUMNS = (
    "scenario", "point", "label", "planner", "trial", "stream", "seed", "success", "failure", "steps",
    "distance", "plan_time_ms", "replans", "plans", "expanded", "risk_exposure",
    "risk_integral", "min_clearance", "path",
    "events", "replan_steps",
)
_JSON_COLUMNS = ("path", "events", "replan_steps")
_INT_COLUMNS = ("point", "trial", "stream", "seed", "success", "steps", "replans", "plans",
                "expanded")
_REAL_COLUMNS = ("distance", "plan_time_ms", "risk_exposure", "risk_integral", "min_clearance")
#: (column, items per entry (0: a scalar), their type, what the message expects)
_JSON_SHAPES = (("path", 2, (int, float), "a list of finite [x, y] points"),
                ("events", 3, int, "a list of [t, row, col] of integers >= 0"),
                ("replan_steps", 0, int, "a list of integers >= 0"))
#: The database and the files SQLite keeps beside it.
_SIDE_FILES = ("", "-journal", "-wal", "-shm")
#: The trials table's CREATE statement alone (for rebuilding it in a migration).
_TRIALS_DDL = "CREATE TABLE IF NOT EXISTS trials" + SCHEMA.split(
    "CREATE TABLE IF NOT EXISTS trials", 1)[1].strip().rstrip(";")

#: The tables and columns a results database must have (a database with extra columns or
#: tables, e.g. from a newer version, is accepted; one missing any of these is refused).
REQUIRED_COLUMNS: dict[str, tuple[str, ...]] = {
    "meta": ("key", "value"),
    "scenarios": ("scenario", "source", "description", "sweep_keys"),
    "points": ("scenario", "point", "params", "spec"),
    "planners": ("scenario", "point", "label", "spec"),
    "trials": TRIAL_COLUMNS,
}


def _plain(row: dict[str, Any]) -> bool:
    """Whether a trial row read without its list columns passes
    :meth:`ResultStore._check_trial` (checked here without building its messages; a row
    that does not is checked there, which names what is wrong)."""
    for c in _INT_COLUMNS:
        v = row[c]
        if type(v) is not int or v < 0:
            return False
    if row["success"] not in (0, 1):
        return False
    for c in _REAL_COLUMNS:
        v = row[c]
        if v is not None and type(v) is not float and type(v) is not int:
            return False
    f = row["failure"]
    return (type(row["scenario"]) is str and type(row["label"]) is str
            and type(row["planner"]) is str and (f is None or type(f) is str))


def _json_text(value: Any) -> str:
    """A list column's JSON: ``value`` encoded, or as it is when it is that text already."""
    return value if isinstance(value, str) else json.dumps(value)


def _is_locked(exc: sqlite3.Error) -> bool:
    text = str(exc).lower()
    return isinstance(exc, sqlite3.OperationalError) and ("locked" in text or "busy" in text)


class ResultStore:
    """A results database in ``DIR/results.sqlite``."""

    def __init__(self, path: str | Path, *, timeout: float = BUSY_TIMEOUT_S,
                 readonly: bool = False) -> None:
        self.path = Path(path)
        self.timeout = float(timeout)
        self.readonly = bool(readonly)
        if self.path.is_dir():
            raise StoreError(f"{self.path}: is not a file (a results database is a file; "
                             "remove what is there or choose another folder)")
        if self.readonly and not self.path.exists():
            raise StoreError(f"{self.path}: no results database here")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StoreError(f"{self.path.parent}: cannot create the results folder: "
                             f"{exc.strerror or exc}") from None
        try:  # SQLite follows links: the database and its journals must not be links
            for suffix in _SIDE_FILES:
                refuse_link(f"{self.path}{suffix}")
            flags = os.O_RDONLY if self.readonly else os.O_RDWR | os.O_CREAT
            os.close(open_nofollow(self.path, flags, 0o644))
        except OSError as exc:
            raise StoreError(f"{exc.filename}: {exc.strerror or exc}") from None
        try:
            self._db = sqlite3.connect(self.path, timeout=self.timeout)
        except sqlite3.Error as exc:
            raise StoreError(f"{self.path}: cannot open the results database: {exc}") from None
        try:
            self._db.execute(f"PRAGMA busy_timeout = {int(self.timeout * 1000)}")
            if self.readonly:  # nothing, not even a trigger in the file, writes through it
                self._db.execute("PRAGMA query_only = ON")
                self._check_readable()
            else:
                self._migrate()  # an older database: trials gain their stream column first
            self._check_schema()
            if not self.readonly:
                self._write(lambda db: db.executescript(SCHEMA))
        except StoreError:
            self._db.close()
            raise
        except sqlite3.Error as exc:
            self._db.close()
            raise self._error(exc) from None

    def _error(self, exc: sqlite3.Error, tries: int = 1) -> StoreError:
        """A one-line StoreError for an SQLite error on this database, after ``tries``
        attempts of a statement (each waiting up to the busy timeout)."""
        if type(exc) is sqlite3.DatabaseError or "not a database" in str(exc) \
                or "malformed" in str(exc):
            return StoreError(f"{self.path}: not a results database, or a damaged one ({exc}); "
                              "move it away or choose another folder")
        if _is_locked(exc):
            pauses = sum(RETRY_PAUSE_S * 2**i for i in range(tries - 1))
            waited = (f"waited {self.timeout:g} s" if tries == 1 else
                      f"tried {tries} times, waiting up to {self.timeout:g} s each time and "
                      f"{pauses:g} s between")
            return StoreError(f"{self.path}: the database is locked by another program "
                              f"({waited}); finished trials are saved, run the same command "
                              "again")
        return StoreError(f"{self.path}: {exc}")

    def _check_readable(self) -> None:
        """A reader needs every table: an empty or older database is refused, not changed."""
        tables = {name for (name,) in self._db.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}
        if not tables:
            raise StoreError(f"{self.path}: an empty database (no results yet)")
        cols = [r[1] for r in self._db.execute("PRAGMA table_info(trials)")]
        if cols and "stream" not in cols:
            raise StoreError(f"{self.path}: written by an older version; `srah run` on this "
                             "folder upgrades it")

    def _check_schema(self) -> None:
        """Refuse a database that is not a results database (tables or columns missing)."""
        tables = {name: [r[1] for r in self._db.execute(f"PRAGMA table_info({name!r})")]
                  for (name,) in self._db.execute(
                      "SELECT name FROM sqlite_master WHERE type = 'table'").fetchall()}
        if not tables:
            return  # a new, empty database
        ours = [t for t in REQUIRED_COLUMNS if t in tables]
        if not ours:
            raise StoreError(f"{self.path}: not a results database (it has the tables "
                             f"{', '.join(sorted(tables))}; expected {', '.join(REQUIRED_COLUMNS)})")
        for table, columns in REQUIRED_COLUMNS.items():
            if table not in tables:
                raise StoreError(f"{self.path}: not a results database of this version "
                                 f"(no table {table!r})")
            missing = [c for c in columns if c not in tables[table]]
            if missing:
                more = f" and {len(missing) - 3} more" if len(missing) > 3 else ""
                raise StoreError(f"{self.path}: not a results database of this version (table "
                                 f"{table!r} has no column {', '.join(map(repr, missing[:3]))}"
                                 f"{more})")

    def _write(self, change: Callable[[sqlite3.Connection], Any]) -> Any:
        """Run ``change`` and commit; retry with a growing pause while another connection
        holds the database locked, so a reader never aborts a run."""
        pause = RETRY_PAUSE_S
        for attempt in range(WRITE_RETRIES + 1):
            try:
                out = change(self._db)
                self._db.commit()
                return out
            except sqlite3.Error as exc:
                try:
                    self._db.rollback()
                except sqlite3.Error:
                    pass
                if not _is_locked(exc) or attempt == WRITE_RETRIES:
                    raise self._error(exc, attempt + 1) from None
                time.sleep(pause)
                pause *= 2

    def _read(self, sql: str, args: Iterable[Any] = ()) -> list[tuple]:
        try:
            return self._db.execute(sql, tuple(args)).fetchall()
        except sqlite3.Error as exc:
            raise self._error(exc) from None

    def _loads(self, text: Any, where: str, kind: type | None = None) -> Any:
        """A stored JSON value (of type ``kind``, nested at most MAX_NESTING deep)."""
        if isinstance(text, str) and len(text) > MAX_TEXT_BYTES * 64:
            raise StoreError(f"{self.path}: {where}: a JSON value of {len(text):,} characters")
        try:
            value = json.loads(text)
            check_nesting(value, where)
        except RecursionError:
            raise StoreError(f"{self.path}: {where}: JSON nested more than {MAX_NESTING} "
                             "deep") from None
        except (TypeError, ValueError) as exc:
            raise StoreError(f"{self.path}: invalid JSON in {where}: {shown(str(exc), 100)}") \
                from None
        if kind is not None and not isinstance(value, kind):
            raise StoreError(f"{self.path}: {where}: expected a JSON "
                             f"{'object' if kind is dict else 'list'}, got {shown(value)}")
        return value

    def _bad(self, where: str, column: str, expected: str, value: Any) -> StoreError:
        return StoreError(f"{self.path}: {where}, column {column}: expected {expected}, got "
                          f"{shown(value)}")

    def _check_trial(self, row: dict[str, Any], where: str) -> None:
        """Refuse a trial row whose values have the wrong type or range."""
        for c in _INT_COLUMNS:
            v = row.get(c, 0)
            if not (isinstance(v, int) and v >= 0):
                raise self._bad(where, c, "an integer >= 0", v)
        if row.get("success", 0) not in (0, 1):
            raise self._bad(where, "success", "0 or 1", row["success"])
        for c in _REAL_COLUMNS:
            v = row.get(c)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
                raise self._bad(where, c, "a number", v)
        for c in ("scenario", "label", "planner"):
            if not isinstance(row.get(c, ""), str):
                raise self._bad(where, c, "text", row[c])
        if row.get("failure") is not None and not isinstance(row["failure"], str):
            raise self._bad(where, "failure", "text or NULL", row["failure"])
        for c, width, kinds, what in _JSON_SHAPES:
            if c not in row:
                continue
            items = row[c]
            ok = isinstance(items, list) and all(
                (isinstance(x, list) and len(x) == width if width else True)
                and all(isinstance(y, kinds) and not isinstance(y, bool) and y >= 0
                        if kinds is int else isinstance(y, kinds) and not isinstance(y, bool)
                        and math.isfinite(y)
                        for y in (x if width else [x]))
                for x in items)
            if not ok:
                raise self._bad(where, c, what, items)

    def _migrate(self) -> None:
        """Give a database written before replication streams its ``stream`` column.

        Its trials become stream 0 (what they are: every earlier run was the unreplicated
        stream), and the primary key gains ``stream``; SQLite cannot change a primary key in
        place, so the table is rebuilt in one transaction.
        """
        db = self._db
        cols = [r[1] for r in db.execute("PRAGMA table_info(trials)")]
        if not cols or "stream" in cols:
            return
        old = [c for c in TRIAL_COLUMNS if c != "stream"]
        missing = [c for c in old if c not in cols]
        if missing:
            raise StoreError(f"{self.path}: its trials table lacks the columns "
                             f"{', '.join(missing)}; it was written by an older, incompatible "
                             "version: move it away and run again")
        try:
            db.execute("BEGIN")
            db.execute("ALTER TABLE trials RENAME TO trials_before_streams")
            db.execute(_TRIALS_DDL)
            db.execute(f"INSERT INTO trials ({', '.join(old)}, stream) "
                       f"SELECT {', '.join(old)}, 0 FROM trials_before_streams")
            db.execute("DROP TABLE trials_before_streams")
            db.commit()
        except BaseException:
            db.rollback()
            raise

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> "ResultStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- writing ---------------------------------------------------------------------------
    def register(self, scenario, points_specs, planner_specs) -> list[str]:
        """Record a scenario's points and planners; return the labels whose stored spec
        differs from the given one (as ``"point P label L"`` or ``"point P"``)."""
        points_specs, planner_specs = list(points_specs), list(planner_specs)

        def change(db: sqlite3.Connection) -> list[str]:
            db.execute(
                "INSERT OR REPLACE INTO scenarios VALUES (?, ?, ?, ?)",
                (scenario.name, scenario.source, scenario.description,
                 json.dumps(scenario.sweep_keys)),
            )
            conflicts = []
            for point, params, spec in points_specs:
                row = db.execute("SELECT spec FROM points WHERE scenario=? AND point=?",
                                 (scenario.name, point)).fetchone()
                if row and row[0] != spec:
                    conflicts.append(f"point {point}")
                elif not row:
                    db.execute("INSERT INTO points VALUES (?, ?, ?, ?)",
                               (scenario.name, point, params, spec))
                for label, pspec in planner_specs:
                    row = db.execute(
                        "SELECT spec FROM planners WHERE scenario=? AND point=? AND label=?",
                        (scenario.name, point, label)).fetchone()
                    if row and row[0] != pspec:
                        conflicts.append(f"point {point} label {label}")
                    elif not row:
                        db.execute("INSERT INTO planners VALUES (?, ?, ?, ?)",
                                   (scenario.name, point, label, pspec))
            return conflicts

        return self._write(change)

    def set_meta(self, key: str, value: str) -> None:
        self._write(lambda db: db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)",
                                          (key, value)))

    def get_meta(self, key: str, default: str | None = None) -> str | None:
        rows = self._read("SELECT value FROM meta WHERE key=?", (key,))
        return default if not rows else rows[0][0]

    def delete_scenario(self, name: str) -> None:
        def change(db: sqlite3.Connection) -> None:
            for table in ("trials", "planners", "points", "scenarios"):
                db.execute(f"DELETE FROM {table} WHERE scenario=?", (name,))
        self._write(change)

    def add_trials(self, rows: Iterable[dict[str, Any]]) -> None:
        """Insert trial rows and commit, so a crash after this call loses none of them.
        While another connection holds the database locked, the write waits and retries.
        A list column given as text is taken as its JSON already (as
        :func:`srah_ompl.experiments.runner.run_block` encodes it)."""
        values = []
        for row in rows:
            row = {"stream": 0, **row}
            values.append(tuple(
                _json_text(row[c]) if c in _JSON_COLUMNS else row[c] for c in TRIAL_COLUMNS
            ))
        self._write(lambda db: db.executemany(
            f"INSERT OR REPLACE INTO trials ({', '.join(TRIAL_COLUMNS)}) "
            f"VALUES ({', '.join('?' * len(TRIAL_COLUMNS))})", values
        ))

    # -- reading ---------------------------------------------------------------------------
    def done(self, scenario: str) -> set[tuple[int, str, int, int]]:
        """(point, label, stream, trial) of every stored trial of a scenario."""
        return set(self._read(
            "SELECT point, label, stream, trial FROM trials WHERE scenario=?", (scenario,)))

    def streams(self, scenario: str, point: int | None = None) -> list[int]:
        """The replication streams that hold trials of a scenario (of one point), ascending."""
        sql, args = "SELECT DISTINCT stream FROM trials WHERE scenario=?", [scenario]
        if point is not None:
            sql += " AND point=?"
            args.append(point)
        return [r[0] for r in self._read(sql + " ORDER BY stream", args)]

    def scenario_names(self) -> list[str]:
        return [r[0] for r in self._read("SELECT scenario FROM scenarios ORDER BY rowid")]

    def scenario_info(self, name: str) -> dict[str, Any]:
        rows = self._read(
            "SELECT source, description, sweep_keys FROM scenarios WHERE scenario=?", (name,))
        if not rows:
            raise KeyError(name)
        source, description, keys = rows[0]
        return {"source": source, "description": description,
                "sweep_keys": self._loads(keys, f"scenarios row {name!r}, column sweep_keys",
                                          list)}

    def points(self, scenario: str) -> list[tuple[int, dict[str, Any], dict[str, Any]]]:
        """(point, params, spec) of a scenario, in sweep order."""
        where = f"points row (scenario {scenario!r}, point {{}}), column {{}}"
        return [(p, self._loads(a, where.format(p, "params"), dict),
                 self._points_spec(s, where.format(p, "spec")))
                for p, a, s in self._read(
                    "SELECT point, params, spec FROM points WHERE scenario=? ORDER BY point",
                    (scenario,))]

    def _points_spec(self, text: Any, where: str) -> dict[str, Any]:
        spec = self._loads(text, where, dict)
        for key in ("world", "dynamics"):
            if not isinstance(spec.get(key), dict):
                raise StoreError(f"{self.path}: {where}: {key!r} must be a JSON object, got "
                                 f"{shown(spec.get(key))}")
        return spec

    def labels(self, scenario: str, point: int) -> list[str]:
        """Planner labels of a point, in the scenario's order."""
        return [r[0] for r in self._read(
            "SELECT label FROM planners WHERE scenario=? AND point=? ORDER BY rowid",
            (scenario, point))]

    def trial_labels(self, scenario: str, point: int | None = None) -> set[str]:
        """The labels that have stored trials in a scenario (at one point), read without
        reading the trials."""
        sql, args = "SELECT DISTINCT label FROM trials WHERE scenario=?", [scenario]
        if point is not None:
            sql += " AND point=?"
            args.append(point)
        out = set()
        for (label,) in self._read(sql, args):
            if not isinstance(label, str):
                raise self._bad(f"trials of scenario {shown(scenario)}", "label", "text", label)
            out.add(label)
        return out

    def planner_specs(self, scenario: str, point: int) -> dict[str, dict[str, Any]]:
        """The planner entry of every label of a point, in the scenario's order."""
        return {lb: self._loads(spec, f"planners row (scenario {scenario!r}, point {point}, "
                                      f"label {lb!r}), column spec", dict)
                for lb, spec in self._read(
                    "SELECT label, spec FROM planners WHERE scenario=? AND point=? ORDER BY rowid",
                    (scenario, point))}

    def trials(self, scenario: str, point: int | None = None, label: str | None = None,
               *, with_paths: bool = False, stream: int | None = None,
               trial: int | None = None) -> Iterator[dict[str, Any]]:
        """Trial rows as dicts, ordered by point, label, stream and trial index; ``stream``
        keeps one replication stream only, ``trial`` one trial index."""
        cols = [c for c in TRIAL_COLUMNS if with_paths or c not in _JSON_COLUMNS]
        sql = f"SELECT {', '.join(cols)} FROM trials WHERE scenario=?"
        args: list[Any] = [scenario]
        if point is not None:
            sql += " AND point=?"
            args.append(point)
        if label is not None:
            sql += " AND label=?"
            args.append(label)
        if stream is not None:
            sql += " AND stream=?"
            args.append(stream)
        if trial is not None:
            sql += " AND trial=?"
            args.append(trial)
        try:
            cursor = self._db.execute(sql + " ORDER BY point, label, stream, trial", args)
            for values in cursor:
                row = dict(zip(cols, values))
                if not with_paths and _plain(row):
                    yield row  # every value of the expected type: nothing to report
                    continue
                where = (f"trials row (scenario {shown(row['scenario'])}, point "
                         f"{shown(row['point'])}, label {shown(row['label'])}, stream "
                         f"{shown(row.get('stream', 0))}, trial {shown(row['trial'])})")
                for c in _JSON_COLUMNS:
                    if c in row:
                        row[c] = self._loads(row[c], f"{where}, column {c}")
                self._check_trial(row, where)
                yield row
        except sqlite3.Error as exc:
            raise self._error(exc) from None
