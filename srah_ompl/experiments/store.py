"""The results database (SQLite): one row per trial per planner, written as trials finish."""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

__all__ = ["ResultStore", "TRIAL_COLUMNS", "SCHEMA"]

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
#: The trials table's CREATE statement alone (for rebuilding it in a migration).
_TRIALS_DDL = "CREATE TABLE IF NOT EXISTS trials" + SCHEMA.split(
    "CREATE TABLE IF NOT EXISTS trials", 1)[1].strip().rstrip(";")


class ResultStore:
    """A results database in ``DIR/results.sqlite``."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._db = sqlite3.connect(self.path)
        self._migrate()
        self._db.executescript(SCHEMA)
        self._db.commit()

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
            raise ValueError(f"{self.path}: its trials table lacks the columns "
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
        db = self._db
        db.execute(
            "INSERT OR REPLACE INTO scenarios VALUES (?, ?, ?, ?)",
            (scenario.name, scenario.source, scenario.description, json.dumps(scenario.sweep_keys)),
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
        db.commit()
        return conflicts

    def set_meta(self, key: str, value: str) -> None:
        self._db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (key, value))
        self._db.commit()

    def get_meta(self, key: str, default: str | None = None) -> str | None:
        row = self._db.execute("SELECT value FROM meta WHERE key=?", (key,)).fetchone()
        return default if row is None else row[0]

    def delete_scenario(self, name: str) -> None:
        for table in ("trials", "planners", "points", "scenarios"):
            self._db.execute(f"DELETE FROM {table} WHERE scenario=?", (name,))
        self._db.commit()

    def add_trials(self, rows: Iterable[dict[str, Any]]) -> None:
        """Insert trial rows and commit, so a crash after this call loses none of them."""
        values = []
        for row in rows:
            row = {"stream": 0, **row}
            values.append(tuple(
                json.dumps(row[c]) if c in _JSON_COLUMNS else row[c] for c in TRIAL_COLUMNS
            ))
        self._db.executemany(
            f"INSERT OR REPLACE INTO trials ({', '.join(TRIAL_COLUMNS)}) "
            f"VALUES ({', '.join('?' * len(TRIAL_COLUMNS))})", values
        )
        self._db.commit()

    # -- reading ---------------------------------------------------------------------------
    def done(self, scenario: str) -> set[tuple[int, str, int, int]]:
        """(point, label, stream, trial) of every stored trial of a scenario."""
        return set(self._db.execute(
            "SELECT point, label, stream, trial FROM trials WHERE scenario=?", (scenario,)))

    def streams(self, scenario: str, point: int | None = None) -> list[int]:
        """The replication streams that hold trials of a scenario (of one point), ascending."""
        sql, args = "SELECT DISTINCT stream FROM trials WHERE scenario=?", [scenario]
        if point is not None:
            sql += " AND point=?"
            args.append(point)
        return [r[0] for r in self._db.execute(sql + " ORDER BY stream", args)]

    def scenario_names(self) -> list[str]:
        return [r[0] for r in self._db.execute("SELECT scenario FROM scenarios ORDER BY rowid")]

    def scenario_info(self, name: str) -> dict[str, Any]:
        row = self._db.execute(
            "SELECT source, description, sweep_keys FROM scenarios WHERE scenario=?", (name,)
        ).fetchone()
        if row is None:
            raise KeyError(name)
        return {"source": row[0], "description": row[1], "sweep_keys": json.loads(row[2])}

    def points(self, scenario: str) -> list[tuple[int, dict[str, Any], dict[str, Any]]]:
        """(point, params, spec) of a scenario, in sweep order."""
        return [(p, json.loads(a), json.loads(s)) for p, a, s in self._db.execute(
            "SELECT point, params, spec FROM points WHERE scenario=? ORDER BY point", (scenario,))]

    def labels(self, scenario: str, point: int) -> list[str]:
        """Planner labels of a point, in the scenario's order."""
        return [r[0] for r in self._db.execute(
            "SELECT label FROM planners WHERE scenario=? AND point=? ORDER BY rowid",
            (scenario, point))]

    def planner_specs(self, scenario: str, point: int) -> dict[str, dict[str, Any]]:
        """The planner entry of every label of a point, in the scenario's order."""
        return {lb: json.loads(spec) for lb, spec in self._db.execute(
            "SELECT label, spec FROM planners WHERE scenario=? AND point=? ORDER BY rowid",
            (scenario, point))}

    def trials(self, scenario: str, point: int | None = None, label: str | None = None,
               *, with_paths: bool = False, stream: int | None = None) -> Iterator[dict[str, Any]]:
        """Trial rows as dicts, ordered by point, label, stream and trial index; ``stream``
        keeps one replication stream only."""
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
        for values in self._db.execute(sql + " ORDER BY point, label, stream, trial", args):
            row = dict(zip(cols, values))
            for c in _JSON_COLUMNS:
                if c in row:
                    row[c] = json.loads(row[c])
            yield row
