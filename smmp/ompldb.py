"""Benchmark results as an SQLite database in the layout of OMPL's benchmark tools.

OMPL's ``ompl_benchmark_statistics.py`` turns benchmark logs into an SQLite database that
Planner Arena (plannerarena.org) opens; ``smmp compare --ompl-db FILE`` writes the same
layout from trials.jsonl rows, so smmp's results open beside OMPL's own benchmarks:

- ``experiments``: one per problem (``name``, ``totaltime``, ``timelimit`` — the time
  budget per action —, ``memorylimit``, ``runcount``, ``version``, ``hostname``,
  ``cpuinfo``, ``date``, ``seed``, ``setup``: the problem's folder and content hash);
- ``plannerConfigs``: one per method and configuration (``name``, ``settings``: the
  resolved stack as JSON);
- ``runs``: one per trial (``experimentid``, ``plannerid`` and a column per property:
  ``solved``, ``time``, ``status`` (an enum), ``seed``, ``base_effort``, ``arm_effort``,
  ``actions``, ``actions_succeeded``, ``fallbacks``, ``failure_kind``);
- ``progress``: per-run progress samples (``runid``, ``time``); smmp records none;
- ``enums``: the values of ``status`` (``success`` and every :class:`smmp.motion.Failure`);
- the views ``bestPlannerConfigsPerExperiment`` and ``bestPlannerConfigs`` (highest mean
  ``solved``, then lowest mean ``time``), as OMPL's script computes them.

The database is built in a temporary file and renamed over ``FILE``.
"""

from __future__ import annotations

import json
import os
import platform
import socket
import sqlite3
import tempfile
from datetime import datetime, timezone
from pathlib import Path
from typing import Mapping

from smmp.motion import Failure

#: ``status`` values of the runs table: 0 is success, then the failure kinds in enum order.
STATUS = ("success", *(f.value for f in Failure))

#: Property columns of ``runs`` beside its keys, with their SQL types (OMPL's log types).
RUN_COLUMNS = (("solved", "BOOLEAN"), ("time", "REAL"), ("status", "ENUM"), ("seed", "INTEGER"),
               ("base_effort", "REAL"), ("arm_effort", "REAL"), ("actions", "INTEGER"),
               ("actions_succeeded", "INTEGER"), ("fallbacks", "INTEGER"), ("failure_kind", "VARCHAR(128)"))

SCHEMA = """
CREATE TABLE experiments (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512), totaltime REAL,
    timelimit REAL, memorylimit REAL, runcount INTEGER, version VARCHAR(128), hostname VARCHAR(1024),
    cpuinfo TEXT, date DATETIME, seed VARCHAR(24), setup TEXT);
CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
CREATE TABLE enums (name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
CREATE TABLE runs (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER, plannerid INTEGER, {columns},
    FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
    FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
CREATE TABLE progress (runid INTEGER, time REAL, PRIMARY KEY (runid, time),
    FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
""".format(columns=", ".join(f"{name} {kind}" for name, kind in RUN_COLUMNS))

#: Mean success and time per planner configuration (and experiment); the best first.
_MEANS = """SELECT plannerid, plannerConfigs.name AS plannerName, experimentid, AVG(solved) AS avg_solved,
    AVG(time) AS avg_total_time FROM runs JOIN plannerConfigs ON plannerConfigs.id = runs.plannerid
    GROUP BY plannerid{per}"""
VIEWS = f"""
CREATE VIEW bestPlannerConfigsPerExperiment AS SELECT plannerid, experimentid, MAX(avg_solved) AS avg_solved,
    avg_total_time FROM ({_MEANS.format(per=", experimentid")}) GROUP BY plannerName, experimentid
    ORDER BY avg_solved DESC, avg_total_time ASC;
CREATE VIEW bestPlannerConfigs AS SELECT plannerid, MAX(avg_solved) AS avg_solved, avg_total_time
    FROM ({_MEANS.format(per="")}) GROUP BY plannerName ORDER BY avg_solved DESC, avg_total_time ASC;
"""


def _status(row: Mapping) -> int:
    if row.get("success"):
        return 0
    failure = row.get("failure")
    return STATUS.index(failure) if failure in STATUS else STATUS.index(Failure.ERROR.value)


def write_ompl_db(path: str | Path, rows: list[dict], stacks: Mapping[str, Mapping], time_limit: float,
                  version: str) -> Path:
    """Write ``rows`` (trials.jsonl rows of one table) to the database ``path``.
    ``stacks``: each method's resolved stack (``Stack.to_dict()``), for plannerConfigs;
    ``time_limit``: the time budget per action; ``version``: e.g. ``smmp 0.1.0``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        con = sqlite3.connect(tmp)
        try:
            _fill(con, rows, stacks, time_limit, version)
            con.commit()
        finally:
            con.close()
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _fill(con: sqlite3.Connection, rows: list[dict], stacks: Mapping[str, Mapping], time_limit: float,
          version: str) -> None:
    con.execute("PRAGMA foreign_keys = ON")
    con.executescript(SCHEMA + VIEWS)
    con.executemany("INSERT INTO enums VALUES (?, ?, ?)", [("status", i, s) for i, s in enumerate(STATUS)])
    date = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M:%S")
    host, cpu = socket.gethostname(), platform.processor() or platform.machine()
    experiments, planners = {}, {}
    for r in rows:
        if r["problem"] not in experiments:
            mine = [x for x in rows if x["problem"] == r["problem"]]
            counts = {}
            for x in mine:
                counts[x["method"]] = counts.get(x["method"], 0) + 1
            setup = json.dumps({"problem": r["problem"], "problem_path": r.get("problem_path"),
                                "problem_hash": r.get("problem_hash")})
            cur = con.execute(
                "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, version, hostname, "
                "cpuinfo, date, seed, setup) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (r["problem"], sum(float(x.get("planning_time_s") or 0.0) for x in mine), time_limit, 0.0,
                 max(counts.values()), version, host, cpu, date, str(min(x["seed"] for x in mine)), setup))
            experiments[r["problem"]] = cur.lastrowid
        config = (r.get("config") or {}).get("hash", "")
        if (r["method"], config) not in planners:
            settings = {"config": config, "stack": stacks.get(r["method"]) or r.get("stack") or {}}
            cur = con.execute("INSERT INTO plannerConfigs (name, settings) VALUES (?, ?)",
                              (r["method"], json.dumps(settings, sort_keys=True, default=list)))
            planners[(r["method"], config)] = cur.lastrowid
        values = (bool(r["success"]), float(r.get("planning_time_s") or 0.0), _status(r), int(r["seed"]),
                  r.get("base_effort_m"), r.get("arm_effort_rad"), len(r.get("actions") or []),
                  sum(bool(s) for s in r.get("step_success") or []), len(r.get("fallbacks") or []),
                  r.get("failure_kind") or "")
        con.execute(f"INSERT INTO runs (experimentid, plannerid, {', '.join(n for n, _ in RUN_COLUMNS)}) "
                    f"VALUES (?, ?, {', '.join('?' * len(RUN_COLUMNS))})",
                    (experiments[r["problem"]], planners[(r["method"], config)], *values))
