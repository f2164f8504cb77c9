"""Property-based tests of the command line on malformed input.

Hypothesis builds broken scenario files (TOML documents from the valid keys with values of
the wrong type, NaN and infinities, huge or negative numbers, unknown keys, bad planner
entries), broken map files (Moving AI .map, ROS .yaml + .pgm), broken .scen files and bad
argument lists. Each one runs through :func:`srah_ompl.cli.main` in this process (a few
also in a subprocess) and must end with exit code 2, exactly one line on stderr and no
traceback. Every generated input is invalid by construction, so no trial ever runs.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import json
import math
import os
import random
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from srah_ompl.base.limits import (
    MAX_CLUSTER_WORKERS,
    MAX_MAP_PIXELS,
    MAX_NESTING,
    MAX_PLANNERS,
    MAX_REPLICATIONS,
    MAX_SWEEP_POINTS,
    MAX_TEXT_BYTES,
    MAX_TOTAL_TRIALS,
    MAX_TRIALS,
)
from srah_ompl.cli import main
from srah_ompl.experiments.guards import MAX_RISK

ROOT = Path(__file__).resolve().parents[1]
FUZZ = settings(max_examples=40, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])
_names = itertools.count()


def run_cli(argv: list[str]) -> tuple[int, str]:
    """``srah argv`` in this process: (exit code, stderr). argparse's SystemExit counts."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code
    return code, err.getvalue()


def assert_one_line_error(argv: list[str], code: int, err: str) -> None:
    assert code == 2, f"exit {code} for {argv}; stderr: {err!r}"
    assert "Traceback" not in err, f"{argv}: {err}"
    assert err.startswith("srah: error: ") and err.endswith("\n"), f"{argv}: {err!r}"
    assert err.count("\n") == 1, f"{argv}: more than one line: {err!r}"


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("fuzz")
    (d / "ok.map").write_text("type octile\nheight 3\nwidth 3\nmap\n...\n...\n...\n")
    return d


def new_file(work: Path, suffix: str, content: str | bytes) -> Path:
    path = work / f"f{next(_names)}{suffix}"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


# ---------------------------------------------------------------------------- TOML writer

def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f'"{k}" = {toml_value(x)}' for k, x in v.items()) + "}"
    raise TypeError(v)


def toml_doc(doc: dict) -> str:
    lines, tables = [], []
    for key, v in doc.items():
        if isinstance(v, dict) and key in ("world", "dynamics"):
            tables.append(f"[{key}]\n" + "".join(f'"{k}" = {toml_value(x)}\n' for k, x in v.items()))
        elif key == "planners" and isinstance(v, list) and v and all(isinstance(e, dict) for e in v):
            for e in v:
                tables.append("[[planners]]\n" + "".join(f'"{k}" = {toml_value(x)}\n'
                                                          for k, x in e.items()))
        else:
            lines.append(f'"{key}" = {toml_value(v)}')
    return "\n".join(lines) + "\n" + "\n".join(tables)


# ------------------------------------------------------------------ malformed scenario files

NAN, INF = math.nan, math.inf
JUNK = st.sampled_from([NAN, INF, -INF, "x", "", True, [], [NAN], {"a": 1}, -1, 2**62, 1e308])
#: For each key, values that are always wrong there.
BAD_TOP = {
    "name": ["../../x", "/tmp/abs", ".hidden", "a b", "", "x/y", 5, True, ["n"]],
    "trials": [0, -1, 10**8, 2.5, NAN, INF, "10", True, [0]],
    "seed": [-1, 2.5, NAN, "0", True, [-1], 2**63],
    "t_max": [0, -3, NAN, INF, 2.5, "300", [], [1, NAN], True],
    "description": None,  # any value is a valid description: not mutated
}
BAD_WORLD = {
    "size": [1, 0, -5, 200_000, 2.5, NAN, INF, "15", True, [], [3, 1]],
    "density": [-0.1, 1.0, 1.5, NAN, INF, -INF, "0.2", True, [], [0.1, NAN]],
    "obstacles": ["poisson", 1, True, NAN, []],
    "start": [[NAN, 0.5], [0.5], [1, 1], "0,0", [0.5, 0.5, 0.5], [INF, 1.0], [-5.5, 0.5], 3],
    "goal": [[0.5, NAN], [2, 2], "g", [99.5, 0.5], [[]], True],
    "start_cell": [[0, 0, 0], [0.5, 0], [-1, 0], [100, 0], "a", NAN],
    "goal_cell": [[NAN, 1], [0], [1, 100], True],
    "goal_radius": [0, -1, NAN, INF, "1", True, [0]],
    "endpoints": ["random"],  # needs a map file: always wrong on a random map
    "unknown_free": [True, 1],  # likewise
}
BAD_DYNAMICS = {
    "p_dyn": [-0.1, 1.5, NAN, INF, -INF, "0.06", True, [], [0.1, NAN]],
    "neighbourhood": [6, 0, NAN, "8", True, 4.0, []],
    "persistent": [1, "yes", NAN],
    "goal_exempt": [0, "no", INF],
    "timing": ["during", 1, NAN, True, []],
}
BAD_PLANNERS = [
    {"name": "nope"}, {"name": 5}, {"label": "x"}, {"name": "srah", "weight": NAN},
    {"name": "srah", "weight": -1}, {"name": "srah", "weight": INF}, {"name": "srah", "connectivity": 6},
    {"name": "srah", "replans": 1}, {"name": "srah", "unknown_key": 1},
    {"name": "srah", "phi_values": [NAN]}, {"name": "srah", "phi_thresholds": [1.5]},
    {"name": "shut-in", "shut_in_q": 2.0}, {"name": "srah", "risk": "lava"},
    {"name": "bfs", "label": "x/../../../lab"}, {"name": "bfs", "label": ""}, {"name": "bfs", "label": 3},
    {"name": "bfs", "label": ".dot"}, {"name": "rrtstar", "budget": 0}, {"name": "rrtstar", "budget": "abc"},
    {"name": "rrtstar", "budget": NAN}, {"name": "rrtstar", "budget": INF}, {"name": "rrtstar", "budget": -5},
    {"name": "rrtstar", "budget": 2**40}, {"name": "rrtstar", "budget": ""}, {"name": "rrtstar", "objective": "speed"},
    {"name": "rrtstar", "risk_weight": -1}, {"name": "rrtstar", "goal_threshold": 0.5},
    {"name": "rrtstar", "robot_radius": NAN}, {"name": "rrtstar", "inflation_factor": 500},
    {"name": "rrtstar", "inflation_factor": 0}, {"name": "rrtstar", "rewiring": "all"},
    {"name": "rrtstar", "risk": "none"}, {"name": "rrtstar", "planner_params": {"setFoo": 1.0}},
    {"name": "rrtstar", "planner_params": {"getRange": 1}}, {"name": "rrtstar", "planner_params": {"solve": 1}},
    {"name": "rrtstar", "planner_params": {"setGoalBias": 5.0}}, {"name": "rrtconnect", "planner_params": {"setRange": -1}},
    {"name": "bitstar", "planner_params": {"setSamplesPerBatch": 0}}, {"name": "fmt", "planner_params": {"setNumSamples": NAN}},
    {"name": "rrtstar", "planner_params": {"setKNearest": "yes"}}, {"name": "prmstar", "planner_params": {"setRange": 1.0}},
    {"name": "rrtstar", "planner_params": 5}, {"name": "srah", "planner_params": {}},
]


@st.composite
def bad_scenarios(draw) -> str:
    doc = {"name": "fz", "trials": 1, "t_max": 20, "world": {"size": 4, "density": 0.0},
           "dynamics": {"p_dyn": 0.0}, "planners": [{"name": "bfs"}]}
    kinds = draw(st.lists(st.sampled_from(["top", "world", "dynamics", "planner", "unknown",
                                           "structure"]), min_size=1, max_size=3))
    for kind in kinds:
        if kind == "top":
            key = draw(st.sampled_from([k for k, v in BAD_TOP.items() if v]))
            doc[key] = draw(st.sampled_from(BAD_TOP[key]))
            if key == "seed" and doc[key] == 2**63:
                doc[key] = 2**63 - 1
                doc["trials"] = 2
        elif kind in ("world", "dynamics"):
            table = BAD_WORLD if kind == "world" else BAD_DYNAMICS
            key = draw(st.sampled_from(sorted(table)))
            if not isinstance(doc[kind], dict):
                doc[kind] = {}
            doc[kind][key] = draw(st.sampled_from(table[key]))
        elif kind == "planner":
            entry = dict(draw(st.sampled_from(BAD_PLANNERS)))
            if draw(st.booleans()) and isinstance(doc["planners"], list):
                doc["planners"] = doc["planners"] + [entry]
            else:
                doc["planners"] = [entry]
        elif kind == "unknown":
            where = draw(st.sampled_from(["", "world", "dynamics", "planner"]))
            key = draw(st.sampled_from(["sizee", "trails", "p_dyn2", "planner", "weigth", "x"]))
            value = draw(JUNK)
            if where == "":
                doc[key] = value
            elif where == "planner" and isinstance(doc["planners"], list) and doc["planners"] \
                    and isinstance(doc["planners"][0], dict):
                doc["planners"][0] = {**doc["planners"][0], key: value}
            elif isinstance(doc.get(where), dict):
                doc[where][key] = value
            else:
                doc[key] = value
        else:
            what = draw(st.sampled_from(["world", "dynamics", "planners", "dup"]))
            if what == "dup":
                doc["planners"] = [{"name": "bfs"}, {"name": "bfs"}]
            elif what == "planners":
                doc["planners"] = draw(st.sampled_from([[], "bfs", [5], [[]], {"name": "bfs"}]))
            else:
                doc[what] = draw(st.sampled_from([5, "x", [1, 2], True]))
    return toml_doc(doc)


@FUZZ
@given(text=bad_scenarios())
def test_malformed_scenarios_exit_2_in_one_line(work, text):
    path = new_file(work, ".toml", text)
    argv = ["run", str(path), "--out", str(work / "out"), "--quiet", "--workers", "1"]
    code, err = run_cli(argv)
    assert_one_line_error(argv + [text], code, err)


@FUZZ
@given(data=st.one_of(
    st.binary(max_size=200).map(lambda b: b"\x00" + b),
    st.text(max_size=200).map(lambda t: "[[[" + t),
    st.sampled_from(["trials = ", "a = 1\na = 2\n", "[world]\n[world]\n", "x = nan nan",
                     '"planners" = [{name = "bfs"}]\n[[planners]]\nname = "bfs"\n'])))
def test_files_that_are_not_toml_exit_2_in_one_line(work, data):
    path = new_file(work, ".toml", data)
    argv = ["run", str(path), "--out", str(work / "out"), "--quiet"]
    code, err = run_cli(argv)
    assert_one_line_error(argv, code, err)


# ----------------------------------------------------------------------- malformed map files

GOOD_ROWS = ["...", ".@.", "..."]


@st.composite
def bad_moving_ai_maps(draw) -> str | bytes:
    header = ["type octile", "height 3", "width 3", "map"]
    rows = list(GOOD_ROWS)
    corrupt = draw(st.sampled_from(["type", "height", "width", "mapline", "row", "char",
                                    "extra", "binary", "empty", "missing_rows", "huge"]))
    if corrupt == "type":
        header[0] = draw(st.sampled_from(["type hex", "type", "typ octile", ""]))
    elif corrupt in ("height", "width"):
        i = 1 if corrupt == "height" else 2
        header[i] = f"{corrupt} " + draw(st.sampled_from(["0", "-3", "nan", "inf", "3.5", "x",
                                                           "", "99999999999999999999"]))
    elif corrupt == "mapline":
        header[3] = draw(st.sampled_from(["mapp", "", "map x"]))
    elif corrupt == "row":
        rows[draw(st.integers(0, 2))] = draw(st.sampled_from(["..", "....", ""]))
    elif corrupt == "char":
        rows[draw(st.integers(0, 2))] = draw(st.sampled_from([".x.", ".\t.", "..\u00e9"]))
    elif corrupt == "extra":
        rows.append(draw(st.sampled_from(["...", "junk"])))
    elif corrupt == "binary":
        return b"type octile\nheight 3\nwidth 3\nmap\n\xff\xfe\x00\n...\n...\n"
    elif corrupt == "empty":
        return ""
    elif corrupt == "missing_rows":
        rows = rows[:draw(st.integers(0, 2))]
    else:
        header[1], header[2] = "height 100000", "width 100000"
    return "\n".join(header + rows) + "\n"


@FUZZ
@given(content=bad_moving_ai_maps())
def test_malformed_moving_ai_maps_exit_2_in_one_line(work, content):
    path = new_file(work, ".map", content)
    # start == goal is refused too, so even a map that happens to parse ends in exit 2
    argv = ["plan", "--map", str(path), "--start", "0.5,0.5", "--goal", "0.5,0.5"]
    code, err = run_cli(argv)
    assert_one_line_error(argv, code, err)


def _pgm(w: int, h: int, maxval: int = 255, data: bytes | None = None, magic=b"P5") -> bytes:
    if data is None:
        data = bytes([254]) * (w * h)
    return magic + f"\n{w} {h}\n{maxval}\n".encode() + data


BAD_YAML_VALUES = {
    "resolution": ["0", "-0.05", "nan", ".inf", "abc", "[1]", ""],
    "origin": ["[0, 0]", "[nan, 0, 0]", "[0, 0, .inf]", "abc", "[a, b, c]", "5"],
    "negate": ["2", "-1", "yes2", "0.5", "nan"],
    "occupied_thresh": ["1.5", "-0.1", "nan", "x"],
    "free_thresh": ["2", "-1", ".nan", "[]"],
    "mode": ["sideways", "1", "[]"],
    "image": ["missing.pgm", '""', "[a]", "/nonexistent/x.pgm"],
}


@st.composite
def bad_ros_maps(draw) -> tuple[str, bytes]:
    fields = {"image": "IMG", "resolution": "0.05", "origin": "[0.0, 0.0, 0.0]", "negate": "0",
              "occupied_thresh": "0.65", "free_thresh": "0.196"}
    pgm = _pgm(3, 3)
    corrupt = draw(st.sampled_from(["value", "missing", "unknown", "pgm", "yaml"]))
    if corrupt == "value":
        key = draw(st.sampled_from(sorted(BAD_YAML_VALUES)))
        fields[key] = draw(st.sampled_from(BAD_YAML_VALUES[key]))
    elif corrupt == "missing":
        del fields[draw(st.sampled_from(["image", "resolution", "origin"]))]
    elif corrupt == "unknown":
        fields[draw(st.sampled_from(["resolutoin", "imag", "x"]))] = "1"
        fields["free_thresh"] = "0.9"  # and above occupied_thresh: wrong either way
    elif corrupt == "pgm":
        pgm = draw(st.sampled_from([
            b"", b"P6\n3 3\n255\n" + bytes(27), b"P5\n3 3\n", _pgm(0, 3), _pgm(3, 3, 0),
            _pgm(3, 3, 70000), _pgm(3, 3, data=bytes(4)), _pgm(100000, 100000, data=bytes(9)),
            b"P5\nx 3\n255\n" + bytes(9), _pgm(2, 2, 10, b"1 2 3 99", b"P2"),
            _pgm(2, 2, 10, b"1 2 a 3", b"P2"), b"\x89PNG\r\n\x1a\n" + bytes(20)]))
    else:
        return draw(st.sampled_from(["", "image: [", "- a\n- b\n", "a: b: c", "{", "\t\x00"])), pgm
    text = "".join(f"{k}: {v}\n" for k, v in fields.items())
    return text, pgm


@FUZZ
@given(case=bad_ros_maps())
def test_malformed_ros_maps_exit_2_in_one_line(work, case):
    text, pgm = case
    image = new_file(work, ".pgm", pgm)
    path = new_file(work, ".yaml", text.replace("IMG", image.name))
    argv = ["plan", "--map", str(path), "--start", "0.01,0.01", "--goal", "0.01,0.01"]
    code, err = run_cli(argv)
    assert_one_line_error(argv, code, err)


# ----------------------------------------------------------------------- malformed .scen files

@st.composite
def bad_scen_files(draw) -> str:
    fields = ["0", "ok.map", "3", "3", "0", "0", "2", "2", "2.82842712"]
    corrupt = draw(st.sampled_from(["version", "field", "count", "empty", "binary"]))
    first = "version 1"
    if corrupt == "version":
        first = draw(st.sampled_from(["version 2", "versio 1", "", "version", "version x"]))
    elif corrupt == "field":
        i = draw(st.integers(2, 8))
        fields[i] = draw(st.sampled_from(["x", "nan", "-1", "1.5", "inf", "", "99999"]
                                         if i < 8 else ["x", "nan", "inf", "-1", ""]))
        if i >= 4 and fields[i] in ("-1", "99999"):
            pass  # off the 3 x 3 map
        elif i in (2, 3) and fields[i] == "99999":
            fields[i] = "0"  # width or height must be positive and the map's
    elif corrupt == "count":
        fields = fields[:draw(st.integers(0, 8))]
    elif corrupt == "empty":
        return ""
    else:
        return "version 1\n\x00\xff\n"
    return first + "\n" + "\t".join(fields) + "\n"


@FUZZ
@given(content=bad_scen_files())
def test_malformed_scen_files_exit_2_in_one_line(work, content):
    path = new_file(work, ".scen", content)
    argv = ["scen", str(path), "--map", str(work / "ok.map")]
    code, err = run_cli(argv)
    assert_one_line_error(argv + [content], code, err)


# --------------------------------------------------------------------- bad argument lists

BAD_NUMBERS = ["nan", "inf", "-inf", "-1", "abc", "", "1e999", "0x10", "99999999999999999999999"]


@st.composite
def bad_argument_lists(draw) -> list[str]:
    command = draw(st.sampled_from(["plan", "run", "scen", "show-trial", "export-ompl",
                                    "figures", "report", "reproduce", "top"]))
    if command == "plan":
        base = ["plan", "--random", "6,0.1,1", "--random-endpoints"]
        bad = draw(st.sampled_from([
            ["--random", draw(st.sampled_from(["6,nan,1", "100000,0.2,0", "6,0.2", "a,b,c",
                                                "6,1.5,1", "6,0.2,-1", "1,0.2,0", "6,inf,1"]))],
            ["--budget", draw(st.sampled_from(["abc", "", "0", "-5", "nan", "1e9", "0s", "99999999999"]))],
            ["--budget", "100"],  # with the grid planner srah
            ["--seed", draw(st.sampled_from(BAD_NUMBERS))],
            ["--goal-radius", draw(st.sampled_from(["nan", "inf", "0", "-1", "x"]))],
            ["--robot-radius", draw(st.sampled_from(["nan", "inf", "-1", "x"]))],
            ["--planner", draw(st.sampled_from(["nope", "", "rrtstr", "SRAH"]))],
            ["--objective", "speed"], ["--start", "0.5,0.5"],
            ["--plot", draw(st.sampled_from(["/nonexistent/dir/a.png", "a.xyz", "noext", "/proc/a.png"]))],
        ]))
        if bad[0] == "--start":
            return ["plan", "--random", "6,0.1,1", "--start", "0.5,0.5"]  # no --goal
        if bad[0] == "--random":
            return ["plan", "--random", bad[1], "--random-endpoints"]
        return base + bad
    if command == "run":
        bad = draw(st.sampled_from([
            ["--trials", draw(st.sampled_from(BAD_NUMBERS + ["0", "100000000"]))],
            ["--workers", draw(st.sampled_from(["0", "x", "-2"]))],
            ["--budget", draw(st.sampled_from(["abc", "", "nan", "0"]))],
            ["--budget", "100"],  # paper-table1 has grid planners only
            ["--out", "/proc/srah-fuzz"],
        ]))
        scenario = draw(st.sampled_from(["paper-table1", "missing-scenario", "/nonexistent.toml"]))
        return ["run", scenario] + bad
    if command == "scen":
        bad = draw(st.sampled_from([
            ["--budget", "abc"], ["--budget", "100"], ["--seed", "-1"], ["--limit", "0"],
            ["--connectivity", "6"], ["--planner", "nope"],
            ["--per-problem", "/nonexistent/dir/x.csv"]]))
        return ["scen", "/nonexistent/a.scen"] + bad
    if command == "show-trial":
        return ["show-trial", "/nonexistent/dir", "--planner", "bfs", "--trial",
                draw(st.sampled_from(["0", "x", "-1", "nan"]))] + draw(st.sampled_from(
                    [[], ["--point", "-1"], ["--point", "x"], ["--gif", "a.png"],
                     ["--out", "a.xyz"], ["--out", "/proc/x.png"]]))
    if command == "export-ompl":
        return ["export-ompl", draw(st.sampled_from(["/nonexistent/dir", "."])),
                draw(st.sampled_from(["/nonexistent/dir/x.log", "/proc/x.log"]))]
    if command in ("figures", "report"):
        return [command, draw(st.sampled_from(["/nonexistent/dir", "/proc/self"]))]
    if command == "reproduce":
        return ["reproduce", "--out", "/proc/srah-fuzz", "--quick",
                draw(st.sampled_from(["--quiet", "--workers=0", "--bogus"]))]
    return draw(st.sampled_from([[], ["frobnicate"], ["--bogus"], ["run"], ["plan"],
                                 ["show-trial", "d"], ["export-ompl", "d"]]))


@FUZZ
@given(argv=bad_argument_lists())
def test_bad_argument_lists_exit_2_in_one_line(work, argv):
    cwd = os.getcwd()
    os.chdir(work)  # relative outputs (a.xyz, noext) land in the scratch folder
    try:
        code, err = run_cli(argv)
    finally:
        os.chdir(cwd)
    assert_one_line_error(argv, code, err)


# --------------------------------------------------------------- a few in a real process

@pytest.mark.parametrize("argv, needle", [
    (["plan", "--random", "6,nan,1", "--random-endpoints"], "--random: RHO"),
    (["plan", "--random", "6,0.1,1", "--random-endpoints", "--budget", "abc"], "--budget"),
    (["run", "paper-table1", "--trials", "100000000"], "too many"),
    (["plan", "--random", "6,0.1,1", "--random-endpoints", "--plot", "a.xyz"], "unknown file type"),
    (["frobnicate"], "invalid choice"),
])
def test_in_a_subprocess_too(tmp_path, argv, needle):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-m", "srah_ompl", *argv], capture_output=True,
                       text=True, timeout=120, env=env, cwd=tmp_path)
    assert_one_line_error(argv, r.returncode, r.stderr)
    assert needle in r.stderr


# ------------------------------------------------- hostile files, under memory and time limits
#
# Each class of hostile input runs in one subprocess that imports the package, then limits
# its own address space to what it uses plus HOSTILE_MB (RLIMIT_AS) and runs every case of
# the class through main() under a CPU-time limit (SIGPROF) and a wall-clock guard against
# hangs (SIGALRM). Every case lives in its own folder; nothing in it outside the results
# folder ``out`` may change.

HOSTILE_MB = 500
HOSTILE_CPU_S = 5
HOSTILE_HANG_S = 60

HOSTILE_CHILD = r"""
import contextlib, io, json, os, resource, signal, sys, time
import matplotlib.image, numpy  # loaded before the limit, as a user's first command would
from srah_ompl.cli import main

class Hang(BaseException):
    pass

def stop(signum, frame):
    raise Hang("cpu" if signum == signal.SIGPROF else "wall")

signal.signal(signal.SIGPROF, stop)
signal.signal(signal.SIGALRM, stop)
cases, limit_mb, cpu_s, hang_s = json.load(sys.stdin)
vm = next(int(line.split()[1]) * 1024 for line in open("/proc/self/status")
          if line.startswith("VmSize:"))
resource.setrlimit(resource.RLIMIT_AS, (vm + limit_mb * 2**20, resource.RLIM_INFINITY))
for case in cases:
    os.chdir(case["cwd"])
    err, out = io.StringIO(), io.StringIO()
    cpu = time.process_time()
    signal.setitimer(signal.ITIMER_PROF, cpu_s)
    signal.alarm(hang_s)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            code = main(case["argv"])
    except Hang as exc:
        code = f"over the {exc} time limit"
    except SystemExit as exc:
        code = exc.code
    except BaseException as exc:
        code = f"{type(exc).__name__}: {exc}"[:500]
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.alarm(0)
    print(json.dumps({"code": code, "err": err.getvalue()[-3000:],
                      "cpu_s": time.process_time() - cpu}), flush=True)
"""

TINY = ('name = "tiny"\ntrials = 2\nt_max = 20\n[world]\nsize = 5\ndensity = 0.0\n'
        '[dynamics]\np_dyn = 0.0\n[[planners]]\nname = "bfs"\n')


def _tree(root: Path) -> dict[str, tuple]:
    """Every entry under ``root`` but the results folders ``out``: kind, size, content."""
    found = {}
    for folder, dirs, files in os.walk(root):
        dirs[:] = [d for d in dirs if d != "out"]
        for name in dirs + files:
            p = Path(folder, name)
            st = p.lstat()
            if p.is_symlink():
                found[str(p)] = ("link", os.readlink(p))
            elif p.is_file():
                found[str(p)] = ("file", st.st_size, st.st_mtime_ns)
            else:
                found[str(p)] = ("other", st.st_mode)
    return found


class Hostile:
    """The cases of one class: each in its own folder under ``root``."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.cases: list[dict] = []

    def folder(self) -> Path:
        d = self.root / f"c{len(self.cases)}"
        d.mkdir()
        (d / "outside").mkdir()
        (d / "outside" / "keep.txt").write_text("untouched\n")
        return d

    def add(self, d: Path, argv: list[str], needle: str | None, *, may_succeed=False,
            what: str = "") -> None:
        """``srah argv`` in folder ``d`` must exit 2 with one line holding ``needle`` (or,
        with ``may_succeed``, exit 0)."""
        self.cases.append({"cwd": str(d), "argv": [str(a) for a in argv], "needle": needle,
                           "may_succeed": may_succeed, "what": what or " ".join(map(str, argv))})

    def run(self) -> None:
        before = _tree(self.root)
        env = {**os.environ, "PYTHONPATH": str(ROOT), "SRAH_MAP_PATH": ""}
        payload = json.dumps([self.cases, HOSTILE_MB, HOSTILE_CPU_S, HOSTILE_HANG_S])
        proc = subprocess.run([sys.executable, "-c", HOSTILE_CHILD], input=payload,
                              capture_output=True, text=True, env=env, cwd=self.root,
                              timeout=HOSTILE_HANG_S * 2 + 30 * len(self.cases))
        results = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
        assert len(results) == len(self.cases), (
            f"the subprocess ended with code {proc.returncode} after {len(results)} of "
            f"{len(self.cases)} cases; stderr:\n{proc.stderr[-3000:]}")
        failures = []
        for case, got in zip(self.cases, results):
            code, err = got["code"], got["err"]
            if case["may_succeed"] and code == 0:
                continue
            ok = (code == 2 and "Traceback" not in err and err.startswith("srah: error: ")
                  and err.count("\n") == 1 and (case["needle"] is None or case["needle"] in err))
            if not ok:
                failures.append(f"{case['what'][:200]}: exit {code!r}, stderr {err[:400]!r}")
        after = _tree(self.root)
        changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
        failures += [f"changed outside the results folder: {k}" for k in changed]
        assert not failures, f"{len(failures)} of {len(self.cases)} cases failed:\n" + \
            "\n".join(failures)


@pytest.fixture
def hostile(tmp_path) -> Hostile:
    return Hostile(tmp_path)


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory) -> Path:
    """A results folder of a finished tiny run, copied into cases that read one."""
    d = tmp_path_factory.mktemp("finished") / "out"
    scenario = d.parent / "tiny.toml"
    scenario.write_text(TINY)
    code, err = run_cli(["run", str(scenario), "--out", str(d), "--quiet", "--workers", "1"])
    assert code == 0, err
    return d


RESULT_FILES = [".lock", "results.sqlite", "results.sqlite-journal", "results.sqlite-wal",
                "REPRODUCTION.md", "figures"]


def test_links_in_the_results_folder_are_never_followed(hostile, finished_run):
    rng = random.Random(1)
    for name in RESULT_FILES:
        for kind in ("dangling", "file", "folder"):
            for command in rng.sample(["run", "report", "figures"], 2):
                d = hostile.folder()
                out = d / "out"
                if command == "run":
                    out.mkdir()
                    (d / "tiny.toml").write_text(TINY)
                else:
                    shutil.copytree(finished_run, out)
                target = {"dangling": d / "outside" / "new",
                          "file": d / "outside" / "keep.txt", "folder": d / "outside"}[kind]
                link = out / name
                if link.is_dir():
                    shutil.rmtree(link)
                elif link.exists():
                    link.unlink()
                link.symlink_to(target)
                argv = {"run": ["run", d / "tiny.toml", "--out", out, "--quiet", "--workers", "1"],
                        "report": ["report", out], "figures": ["figures", out]}[command]
                # A file written whole replaces the link; report and figures take no lock,
                # only figures writes figures/: exit 0 is right for those. A refusal names
                # the link, or the folder when a link makes its results.sqlite missing.
                may_succeed = name == "REPRODUCTION.md" or (
                    name == ".lock" and command != "run") or (
                    name == "figures" and command != "figures")
                hostile.add(d, argv, str(out), may_succeed=may_succeed,
                            what=f"{command} with {name} -> {kind}")
    hostile.run()


def test_inputs_that_are_not_regular_files_are_refused(hostile, work):
    rng = random.Random(2)
    specials = ["/dev/zero", "/dev/urandom", "fifo", "folder", "link-to-zero"]
    for special in specials:
        d = hostile.folder()
        path = {"fifo": d / "in.fifo", "folder": d / "in.dir",
                "link-to-zero": d / "zero.map"}.get(special, Path(special))
        if special == "fifo":
            os.mkfifo(path)
        elif special == "folder":
            path.mkdir()
        elif special == "link-to-zero":
            path.symlink_to("/dev/zero")
        map_path = d / "m.map" if special in ("fifo", "folder") else path
        if special in ("fifo", "folder"):
            if special == "fifo":
                os.mkfifo(map_path)
            else:
                map_path.mkdir()
        (d / "s.toml").write_text(TINY.replace('density = 0.0\n', f'map = "{map_path}"\n'
                                               'start = [0.5, 0.5]\ngoal = [2.5, 2.5]\n')
                                  .replace("size = 5\n", ""))
        (d / "p.scen").write_text(f"version 1\n0\t{map_path}\t3\t3\t0\t0\t2\t2\t2.83\n")
        (d / "r.yaml").write_text(f"image: {path}\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                  "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
        out = d / "out"
        cases = [(["run", path, "--out", out, "--quiet"], str(path)),
                 (["run", d / "s.toml", "--out", out, "--quiet"], str(map_path)),
                 (["plan", "--map", map_path, "--start", "0.5,0.5", "--goal", "2.5,2.5"],
                  str(map_path)),
                 (["scen", path, "--map", work / "ok.map"], str(path)),
                 (["scen", d / "p.scen"], str(d / map_path.name)),  # looked for beside it
                 (["plan", "--map", d / "r.yaml", "--start", "0.01,0.01", "--goal", "0.1,0.1"],
                  str(path))]
        for argv, needle in rng.sample(cases, 4):
            hostile.add(d, argv, needle)
    hostile.run()


def _png_header(width: int, height: int) -> bytes:
    """A PNG signature and IHDR chunk declaring width x height 8-bit grey, then a tiny IDAT."""
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(
            ">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
            + chunk(b"IDAT", zlib.compress(b"\x00" * 1000)) + chunk(b"IEND", b""))


def _ros_yaml(d: Path, image: str, **fields: str) -> Path:
    doc = {"image": image, "resolution": "0.05", "origin": "[0.0, 0.0, 0.0]", "negate": "0",
           "occupied_thresh": "0.65", "free_thresh": "0.196", **fields}
    path = d / f"m{len(list(d.iterdir()))}.yaml"
    path.write_text("".join(f"{k}: {v}\n" for k, v in doc.items()))
    return path


def _plan_map(path: Path) -> list:
    return ["plan", "--map", path, "--start", "0.01,0.01", "--goal", "0.11,0.11"]


def _big_side_pairs(rng: random.Random, n: int) -> list[tuple[int, int]]:
    """Declared map sizes above the pixel bound: (width, height), each side <= 12 digits."""
    out = [(25_000, 25_000), (10**12, 1), (1, 10**12), (20_001, 20_000)]
    while len(out) < n:
        w = rng.randint(1, 10**rng.randint(1, 12))
        h = MAX_MAP_PIXELS // w + rng.randint(1, 10**6)
        if h < 10**12:
            out.append((w, h))
    return out


def test_counts_and_sizes_above_their_bounds_are_refused_before_allocation(hostile, work):
    rng = random.Random(3)
    d = hostile.folder()
    out = d / "out"

    def scenario(text: str) -> Path:
        path = d / f"s{len(hostile.cases)}.toml"
        path.write_text(text)
        return path

    # run size: replications, trials x replications, sweep points, planners, --trials, --cluster
    for reps in [MAX_REPLICATIONS + 1, 10**7, 10**12, 10**30] + [
            rng.randint(MAX_REPLICATIONS + 1, 10**15) for _ in range(3)]:
        text = TINY.replace("trials = 2", f"trials = 2\nreplications = {reps}")
        hostile.add(d, ["run", scenario(text), "--out", out], "replications")
    for _ in range(4):
        trials = rng.randint(10**4, MAX_TOTAL_TRIALS)
        reps = min(MAX_REPLICATIONS, MAX_TOTAL_TRIALS // trials + rng.randint(1, 100))
        text = TINY.replace("trials = 2", f"trials = {trials}\nreplications = {reps}")
        hostile.add(d, ["run", scenario(text), "--out", out], "trials x replications")
    for _ in range(5):
        lengths = [rng.randint(10, 1000) for _ in range(3)]
        while math.prod(lengths) <= MAX_SWEEP_POINTS:
            lengths[rng.randrange(3)] *= 10
        text = TINY.replace("density = 0.0", "density = [" + ", ".join(
            f"{i / (2 * lengths[0]):.6f}" for i in range(lengths[0])) + "]")
        text = text.replace("t_max = 20", "t_max = [" + ", ".join(
            str(20 + i) for i in range(lengths[1])) + "]")
        text = text.replace("p_dyn = 0.0", "p_dyn = [" + ", ".join(
            f"{i / lengths[2]:.6f}" for i in range(lengths[2])) + "]")
        hostile.add(d, ["run", scenario(text), "--out", out], "sweep")
    many = TINY + "".join(f'[[planners]]\nname = "bfs"\nlabel = "b{i}"\n'
                          for i in range(MAX_PLANNERS))
    hostile.add(d, ["run", scenario(many), "--out", out], "planners")
    sweep = TINY.replace("density = 0.0", "density = [0.0, 0.1]")
    hostile.add(d, ["run", scenario(sweep), "--out", out, "--trials", str(MAX_TRIALS)],
                "trials x replications")
    for k in [MAX_CLUSTER_WORKERS + 1, 100_000, 10**30, rng.randint(257, 10**9)]:
        hostile.add(d, ["run", scenario(TINY), "--out", out, "--cluster", f"local:{k}"],
                    "--cluster")
    # map pixels declared in headers: PGM (P5, P2), PNG, Moving AI
    for i, (w, h) in enumerate(_big_side_pairs(rng, 12)):
        kind = ["P5", "P2", "png", "map"][i % 4]
        if kind == "png" and max(w, h) >= 2**31:  # PNG sides are below 2^31
            w, h = 25_000 + i, 25_000
        if kind == "map":
            path = d / f"big{i}.map"
            path.write_text(f"type octile\nheight {h}\nwidth {w}\nmap\n...\n")
            hostile.add(d, ["plan", "--map", path, "--start", "0.5,0.5", "--goal", "1.5,0.5"],
                        str(path))
            continue
        image = d / (f"big{i}.png" if kind == "png" else f"big{i}.pgm")
        image.write_bytes(_png_header(w, h) if kind == "png"
                          else _pgm(w, h, data=b"0 " * 8 if kind == "P2" else bytes(8),
                                    magic=kind.encode()))
        hostile.add(d, _plan_map(_ros_yaml(d, image.name)), str(image))
    # file sizes
    padding = "# " + "x" * 1000 + "\n"
    big = scenario(TINY + padding * ((MAX_TEXT_BYTES // len(padding)) + rng.randint(1, 50)))
    hostile.add(d, ["run", big, "--out", out], str(big))
    yaml_big = _ros_yaml(d, "m.pgm")
    yaml_big.write_text(yaml_big.read_text() + padding * (MAX_TEXT_BYTES // len(padding) + 1))
    hostile.add(d, _plan_map(yaml_big), str(yaml_big))
    # nesting depth: TOML, YAML, and YAML aliases that would expand
    for depth in [MAX_NESTING + 1, 100, 990, 5000, rng.randint(MAX_NESTING + 1, 3000)]:
        text = TINY.replace("t_max = 20", "t_max = 20\ndescription = " + "[" * depth
                            + "]" * depth)
        hostile.add(d, ["run", scenario(text), "--out", out], "nested")
        nested = _ros_yaml(d, "m.pgm", origin="[" * depth + "0" + "]" * depth)
        hostile.add(d, _plan_map(nested), str(nested))
    for levels in [3, 6, 9, rng.randint(4, 12)]:
        laughs = 'a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]\n' + "".join(
            f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]\n" for i in range(1, levels))
        bomb = _ros_yaml(d, "m.pgm", origin=f"*a{levels - 1}")
        bomb.write_text(laughs + bomb.read_text())
        hostile.add(d, _plan_map(bomb), str(bomb))
    hostile.run()


def test_scenario_values_that_would_fail_in_a_worker_are_refused_at_load(hostile, work):
    rng = random.Random(4)
    d = hostile.folder()
    out = d / "out"

    def huge(low: float) -> float:
        return float(f"1e{rng.randint(max(1, int(math.log10(low)) + 1), 308)}")

    def scenario(world: str, planner: str) -> Path:
        path = d / f"s{len(hostile.cases)}.toml"
        text = TINY.replace("density = 0.0", world).replace('name = "bfs"', planner)
        if "map =" in world:  # a map file: the random map's size does not apply
            text = text.replace("size = 5\n", "")
        path.write_text(text)
        return path

    random_map = "density = 0.0"
    file_map = f'map = "{work / "ok.map"}"\nstart = [0.5, 0.5]\ngoal = [2.5, 2.5]'
    # (world, start-goal distance, diagonal): a goal disc between the two holds the start
    for world_text, dist, diagonal in ((random_map, 4 * 2**0.5, 5 * 2**0.5),
                                       (file_map, 2 * 2**0.5, 3 * 2**0.5)):
        cases = [
            (f"{world_text}\ngoal_radius = {huge(10)!r}", 'name = "bfs"', "goal_radius"),
            (f"{world_text}\ngoal_radius = {rng.uniform(dist + 0.01, diagonal - 0.01):.3f}",
             'name = "bfs"', "goal region"),
            (world_text, f'name = "srah"\nrobot_radius = {huge(10)!r}', "robot_radius"),
            (world_text, f'name = "dstar-lite"\nrobot_radius = {huge(10)!r}', "robot_radius"),
            (world_text, f'name = "rrtstar"\nbudget = 50\nrobot_radius = {huge(10)!r}',
             "robot_radius"),
            (world_text, f'name = "shut-in"\nshut_in_scale = {huge(MAX_RISK)!r}', "shut_in_scale"),
            (world_text, f'name = "srah"\nphi_values = [{huge(MAX_RISK)!r}, 1.0]', "phi_values"),
            (world_text, f'name = "dstar-lite-srah"\nphi_values = [{rng.uniform(16, MAX_RISK)!r}, '
                         '1.0]', "phi_values: D* Lite"),
            (world_text, f'name = "rrtstar"\nbudget = 50\nrisk_weight = {huge(MAX_RISK)!r}',
             "risk_weight"),
            (world_text, f'name = "srah"\nweight = {huge(MAX_RISK)!r}', "weight"),
        ]
        for world, planner, needle in cases:
            hostile.add(d, ["run", scenario(world, planner), "--out", out, "--quiet",
                            "--workers", "1"], needle)
    hostile.run()


def test_numbers_of_too_many_digits_are_refused_in_one_line(hostile, work):
    rng = random.Random(5)
    d = hostile.folder()
    for n in [6, 20, 25, rng.randint(6, 19)]:  # a P2 sample above 65535
        image = d / f"s{n}.pgm"
        image.write_bytes(_pgm(2, 1, 255, b"1 " + str(10**(n - 1) + 7).encode(), b"P2"))
        hostile.add(d, _plan_map(_ros_yaml(d, image.name)), str(image))
    for n in [13, 40, 4301, 5000, rng.randint(13, 6000)]:  # header numbers
        number = "9" * n
        for field in range(3):
            image = d / f"h{n}-{field}.pgm"
            header = ["3", "3", "255"]
            header[field] = number
            image.write_bytes(b"P5\n" + " ".join(header).encode() + b"\n" + bytes(9))
            hostile.add(d, _plan_map(_ros_yaml(d, image.name)), str(image))
        path = d / f"w{n}.map"
        path.write_text(f"type octile\nheight 3\nwidth {number}\nmap\n...\n...\n...\n")
        hostile.add(d, ["plan", "--map", path, "--start", "0.5,0.5", "--goal", "1.5,0.5"],
                    str(path))
        scen = d / f"p{n}.scen"
        scen.write_text(f"version 1\n0\tok.map\t3\t3\t{number}\t0\t2\t2\t2.83\n")
        hostile.add(d, ["scen", scen, "--map", work / "ok.map"], str(scen))
        toml = d / f"t{n}.toml"
        toml.write_text(TINY.replace("trials = 2", f"trials = {number}"))
        hostile.add(d, ["run", toml, "--out", d / "out"], str(toml))
        hostile.add(d, _plan_map(_ros_yaml(d, "m.pgm", resolution=number)), ".yaml")
        if n >= 20:  # above 2^63 - 1
            hostile.add(d, ["plan", "--random", "6,0.1,1", "--random-endpoints", "--seed",
                            number], "--seed")
    hostile.run()


def _damage(db: Path, sql: str, args: tuple = ()) -> None:
    con = sqlite3.connect(db)
    con.execute(sql, args)
    con.commit()
    con.close()


def test_damaged_stored_rows_are_named_and_reads_write_nothing(hostile, finished_run):
    rng = random.Random(6)
    trial0 = "scenario = 'tiny' AND trial = 0"
    deep = "[" * 3000 + "]" * 3000
    commands = {"report": lambda out: ["report", out], "figures": lambda out: ["figures", out],
                "export": lambda out: ["export-ompl", out, out / "x.log"],
                "show": lambda out: ["show-trial", out, "--planner", "bfs", "--trial", "0",
                                     "--out", out / "t.png"]}
    damages = [  # (SQL, the column the message names, a command that reads it)
        ("UPDATE points SET params = '[1, 2]'", "column params", "report"),
        ("UPDATE points SET spec = '{\"world\": [1], \"dynamics\": {}}'", "column spec", "show"),
        ("UPDATE planners SET spec = '[\"bfs\"]'", "column spec", "export"),
        ("UPDATE scenarios SET sweep_keys = '{\"a\": 1}'", "column sweep_keys", "report"),
        (f"UPDATE trials SET steps = 'abc' WHERE {trial0}", "column steps", "report"),
        (f"UPDATE trials SET success = 7 WHERE {trial0}", "column success", "export"),
        (f"UPDATE trials SET distance = 'far' WHERE {trial0}", "column distance", "report"),
        (f"UPDATE trials SET trial = -{rng.randint(1, 10**6)} WHERE {trial0}", "column trial",
         "figures"),
        (f"UPDATE trials SET path = '{deep}' WHERE {trial0}", "column path", "show"),
        (f"UPDATE trials SET path = '[[1, \"x\"]]' WHERE {trial0}", "column path", "show"),
        (f"UPDATE trials SET events = '[[0, 1]]' WHERE {trial0}", "column events", "show"),
        (f"UPDATE trials SET replan_steps = '{{\"a\": 1}}' WHERE {trial0}",
         "column replan_steps", "show"),
    ]
    for i, (sql, needle, reader) in enumerate(damages):
        other = rng.choice(sorted(set(commands) - {reader}))  # may not read the column
        for name in (reader, other) if i % 3 == 0 else (reader,):
            d = hostile.folder()
            shutil.copytree(finished_run, d / "out")
            _damage(d / "out" / "results.sqlite", sql)
            hostile.add(d, commands[name](d / "out"), needle, may_succeed=name == other,
                        what=f"{name} after {sql[:80]}")
    for _ in range(3):  # events off the 5 x 5 map
        d = hostile.folder()
        shutil.copytree(finished_run, d / "out")
        r, c = rng.choice([(rng.randint(5, 10**9), 0), (0, rng.randint(5, 10**9))])
        _damage(d / "out" / "results.sqlite",
                f"UPDATE trials SET events = '[[0, {r}, {c}]]' WHERE {trial0}")
        hostile.add(d, ["show-trial", d / "out", "--planner", "bfs", "--trial", "0", "--out",
                        d / "out" / "t.png"], "column events")
    # A trigger in the file: readers open the database query-only, so it never fires.
    digests = {}
    for command in commands.values():
        d = hostile.folder()
        shutil.copytree(finished_run, d / "out")
        db = d / "out" / "results.sqlite"
        con = sqlite3.connect(db)
        con.executescript("CREATE TABLE spill (x); CREATE TRIGGER t AFTER INSERT ON meta "
                          "BEGIN INSERT INTO spill VALUES (1); END;"
                          "CREATE TRIGGER u AFTER UPDATE ON meta BEGIN INSERT INTO spill "
                          "VALUES (2); END;")
        con.close()
        digests[db] = db.read_bytes()
        hostile.add(d, command(d / "out"), None, may_succeed=True, what=f"{command(d / 'out')[0]}"
                    " with a trigger")
    hostile.run()
    for db, data in digests.items():
        assert db.read_bytes() == data, f"{db} was written by a reader"


def test_special_files_in_the_results_folder_are_named(hostile):
    for name in (".lock", "results.sqlite", "results.sqlite-journal"):
        for kind in ("fifo", "folder"):
            d = hostile.folder()
            (d / "tiny.toml").write_text(TINY)
            (d / "out").mkdir()
            path = d / "out" / name
            os.mkfifo(path) if kind == "fifo" else path.mkdir()
            hostile.add(d, ["run", d / "tiny.toml", "--out", d / "out", "--quiet", "--workers",
                            "1"], str(path), what=f"{name} as a {kind}")
    hostile.run()


def test_a_lock_wait_message_says_how_long_it_waited(tmp_path, monkeypatch):
    from srah_ompl.experiments import store as store_module
    from srah_ompl.experiments.store import ResultStore, StoreError

    db = tmp_path / "results.sqlite"
    writer = ResultStore(db, timeout=0.01)
    holder = sqlite3.connect(db)
    holder.execute("BEGIN EXCLUSIVE")
    try:
        monkeypatch.setattr(store_module, "RETRY_PAUSE_S", 0.001)
        with pytest.raises(StoreError) as read:  # a read waits once
            ResultStore(db, timeout=0.01, readonly=True)
        assert "waited 0.01 s)" in str(read.value) and "times" not in str(read.value)
        with pytest.raises(StoreError) as write:  # a write retries
            writer.set_meta("k", "v")
        tries = store_module.WRITE_RETRIES + 1
        assert f"tried {tries} times, waiting up to 0.01 s each time" in str(write.value)
    finally:
        holder.rollback()
        holder.close()
        writer.close()


def test_the_readme_lists_every_bound_with_its_value():
    from srah_ompl.base import limits

    text = (ROOT / "README.md").read_text(encoding="utf-8").split("## Bad input", 1)[1]
    text = text.split("\n## ", 1)[0]
    bounds = {"MAX_TRIALS": limits.MAX_TRIALS, "MAX_TOTAL_TRIALS": limits.MAX_TOTAL_TRIALS,
              "MAX_REPLICATIONS": limits.MAX_REPLICATIONS,
              "MAX_SWEEP_POINTS": limits.MAX_SWEEP_POINTS, "MAX_PLANNERS": limits.MAX_PLANNERS,
              "MAX_CLUSTER_WORKERS": limits.MAX_CLUSTER_WORKERS,
              "MAX_MAP_SIDE": limits.MAX_MAP_SIDE, "MAX_MAP_PIXELS": limits.MAX_MAP_PIXELS,
              "MAX_TEXT_BYTES": limits.MAX_TEXT_BYTES, "MAX_DATA_BYTES": limits.MAX_DATA_BYTES,
              "MAX_NESTING": limits.MAX_NESTING, "MAX_HEADER_DIGITS": limits.MAX_HEADER_DIGITS,
              "MAX_SEED": limits.MAX_SEED, "MAX_RISK": int(MAX_RISK)}
    assert set(bounds) - {"MAX_RISK"} == {n for n in limits.__all__ if n.startswith("MAX_")}
    rows = [line.rsplit("|", 2)[1].strip() for line in text.splitlines()
            if line.startswith("| ") and line.count("|") == 3]
    for name, value in bounds.items():
        assert any(r.split()[0] == f"{value:,}" for r in rows if r), f"{name} = {value:,}"
    assert f"{HOSTILE_MB} MB" in text and f"{HOSTILE_CPU_S} s" in text
