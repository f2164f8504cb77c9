"""The `srah` command: run scenarios, reproduce the paper, render reports."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import signal
import sys
import time
from concurrent.futures.process import BrokenProcessPool
from dataclasses import replace
from pathlib import Path

from srah_ompl import __version__
from srah_ompl.analysis.ours import OURS_SCENARIOS
from srah_ompl.analysis.paper import (
    CONTINUOUS_SCENARIOS,
    MAP_SCENARIOS,
    PAPER_SCENARIOS,
    QUICK_TRIALS,
)
from srah_ompl.analysis.outputs import write_outputs
from srah_ompl.analysis.readme import ReadmeError, write_readme_tables
from srah_ompl.analysis.report import SKIPPED_META, write_report
from srah_ompl.analysis.summary import summarise_scenario
from srah_ompl.analysis.tables import format_params, length_table, paired_lines, planner_table
from srah_ompl.api import plan
from srah_ompl.base.budget import Budget
from srah_ompl.base.limits import MAX_CLUSTER_WORKERS, shown
from srah_ompl.base.planner import YAW_TOLERANCE
from srah_ompl.base.settings import SEED, Check, Finite, IntRange, Positive
from srah_ompl.planners.registry import (
    DEFAULT_PLANNER,
    check_budget_applies,
    choices_of,
    is_continuous,
    planner_names,
    settings_markdown,
    spec,
    validate_planner_entry,
)
from srah_ompl.base.units import unit_name
from srah_ompl.experiments import cluster
from srah_ompl.experiments.lock import FolderBusy, FolderLock
from srah_ompl.experiments.ompl_log import export_ompl
from srah_ompl.experiments.runner import TrialsFailed, frame_of, run_scenario
from srah_ompl.experiments.scen import JSON_KEYS as SCEN_JSON_KEYS
from srah_ompl.experiments.scen import run_scen, write_per_problem
from srah_ompl.experiments.scenario import MAP_PATH_ENV, ScenarioError, load_scenario
from srah_ompl.experiments.store import ResultStore, StoreError
from srah_ompl.path_files import PATH_FORMATS, write_poses
from srah_ompl.progress import Progress
from srah_ompl.worlds.map_files import MapError, load_map
from srah_ompl.worlds.map_world import map_world
from srah_ompl.worlds.world import MAX_SIZE, GridMap, World, random_world

__all__ = ["main", "join_negative_points"]

EXIT_USAGE = 2
EXIT_FAILED = 1
#: The default of --scheduler: the address of a running Dask scheduler.
SCHEDULER_ENV = "SRAH_SCHEDULER"


class UsageError(Exception):
    """A mistake in the command line or an input file: reported in one line, exit code 2."""


def _image_formats() -> list[str]:
    """The file types matplotlib can save (loads matplotlib's backend base, not pyplot)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return sorted(FigureCanvasBase.get_supported_filetypes())


def _output_file(path: str, what: str, formats: list[str] | None = None, *,
                 make_parent: bool = False) -> Path:
    """Check, before any work, that ``path`` can be written (and has one of ``formats``)."""
    out = Path(path)
    if formats is not None and out.suffix.lower().lstrip(".") not in formats:
        got = f"unknown file type {out.suffix!r}" if out.suffix else "the name has no file type"
        raise UsageError(f"{what} {path}: {got}; use one of "
                         + ", ".join("." + f for f in formats))
    if out.is_dir():
        raise UsageError(f"{what} {path}: is a folder; give a file name")
    parent = out.parent
    if make_parent:
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(f"{what} {path}: cannot create the folder {parent}: "
                             f"{exc.strerror or exc}") from None
    if not parent.is_dir():
        raise UsageError(f"{what} {path}: the folder {parent} does not exist")
    existed = out.exists()
    try:
        with open(out, "a"):
            pass
    except OSError as exc:
        raise UsageError(f"{what} {path}: cannot write there: {exc.strerror or exc}") from None
    if not existed:
        out.unlink()
    return out


def _os_error(exc: OSError) -> str:
    """One line for an OSError: the file and the reason."""
    where = f"{exc.filename}: " if exc.filename else ""
    return f"{where}{exc.strerror or exc}"


class _Parser(argparse.ArgumentParser):
    """argparse with its errors in one line (no usage block): ``srah: error: ...``."""

    def error(self, message: str):
        command = self.prog.partition(" ")[2]
        where = f"{command}: " if command else ""
        self.exit(EXIT_USAGE, f"srah: error: {where}{message} (see {self.prog} --help)\n")


def _whole(text: str, noun: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {noun}, got {shown(text)}") from None


def _in_range(value: int, check: Check, noun: str) -> int:
    try:
        return check("x", value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {noun} in [0, 2^63 - 1], got "
                                         f"{shown(value)}") from None


def _seed(text: str) -> int:
    return _in_range(_whole(text, "an integer seed"), SEED, "a seed")


def _index(text: str) -> int:
    return _in_range(_whole(text, "an integer >= 0"), SEED, "an integer")


def _budget(text: str) -> str:
    try:
        Budget.parse(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def _ompl_only(budget: str | None, planners, where: str | None = None) -> None:
    if budget is not None:
        try:
            check_budget_applies(planners, "--budget", where)
        except ValueError as exc:
            raise UsageError(str(exc)) from None


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {shown(text)}") \
            from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {shown(value)}")
    return value


def _local_cluster(text: str) -> int:
    kind, _, count = text.partition(":")
    try:
        value = int(count)
    except ValueError:
        value = 0
    if kind != "local" or value < 1:
        raise argparse.ArgumentTypeError(f"expected local:K (K worker processes), got "
                                         f"{shown(text)}")
    if value > MAX_CLUSTER_WORKERS:
        raise argparse.ArgumentTypeError(f"local:{value} is too many workers: at most "
                                         f"{MAX_CLUSTER_WORKERS} (each one a process of about "
                                         "150 MB)")
    return value


def _scheduler_address(text: str) -> str:
    try:
        return cluster.check_address(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _add_cluster_options(cmd: argparse.ArgumentParser) -> None:
    where = cmd.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_positive_int, help="processes (default: all cores)")
    where.add_argument("--scheduler", metavar="ADDRESS", type=_scheduler_address,
                       help="run the trials on the Dask cluster of this scheduler, e.g. "
                            f"tcp://10.0.0.5:8786 (default: ${SCHEDULER_ENV}, if set)")
    where.add_argument("--cluster", metavar="local:K", type=_local_cluster,
                       help="run the trials on a Dask cluster of K worker processes started here")
    cmd.add_argument("--worker-timeout", metavar="SECONDS", type=_seconds,
                     default=cluster.WORKER_TIMEOUT_S,
                     help="with --scheduler or --cluster: give up when no Dask worker has "
                          f"joined after this long (default {cluster.WORKER_TIMEOUT_S:g} s)")


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and 0 < value <= 86400):
        raise argparse.ArgumentTypeError(f"expected seconds in (0, 86400], got {shown(text)}")
    return value


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="srah", description="Risk-aware path planning: the SRAH paper reproduced and extended.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="run a scenario file and print a summary table")
    run.add_argument("scenario", help="a scenario .toml file, or a bundled scenario's name")
    run.add_argument("--out", default=None, help="results folder (default: results/<scenario name>)")
    run.add_argument("--trials", type=_positive_int, help="override the scenario's trial count")
    _add_cluster_options(run)
    run.add_argument("--budget", metavar="N|Ts", type=_budget,
                     help="budget of every OMPL planner: iterations (2000) or seconds (0.5s)")
    run.add_argument("--force", action="store_true", help="recompute results already stored")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--json", action="store_true", help="print the summary as JSON")

    rep = sub.add_parser("reproduce", help="run every paper scenario and write REPRODUCTION.md")
    rep.add_argument("--out", default="reproduction", help="output folder (default: reproduction)")
    rep.add_argument("--quick", action="store_true", help="few trials: a smoke test, not evidence")
    rep.add_argument("--continuous", action="store_true",
                     help="also run the continuous-vs-grid, continuous-static, ros-dynamic and "
                          "car-like scenarios (ros-dynamic and car-like need the ROS maps on "
                          "SRAH_MAP_PATH)")
    rep.add_argument("--ours", action="store_true",
                     help="also run the evaluation of our risk model, the shut-in hazard")
    _add_cluster_options(rep)
    rep.add_argument("--force", action="store_true", help="recompute results already stored")
    rep.add_argument("--quiet", action="store_true", help="no progress bar")

    pl = sub.add_parser("plan", help="plan once on a map and print cost, length, risk and time",
                        epilog="exit status: 0 with a path; 1 without one (no path exists, or "
                               "an OMPL planner's budget ran out), --json or not; 2 on a usage "
                               "error")
    src = pl.add_mutually_exclusive_group(required=True)
    src.add_argument("--map", help="a map file: Moving AI .map or ROS map_server .yaml")
    src.add_argument("--random", metavar="N,RHO,SEED", help="the paper's random N x N map")
    pl.add_argument("--start", metavar="X,Y[,YAW]",
                    help="start point in the map frame (metres for a ROS map, cells "
                         "otherwise), optionally with a yaw in radians")
    pl.add_argument("--goal", metavar="X,Y[,YAW]",
                    help="goal point (or pose, yaw in radians) in the map frame")
    pl.add_argument("--goal-yaw-tolerance", type=float, metavar="RAD",
                    help="how close to the goal yaw a path must end (radians, default 0.1)")
    pl.add_argument("--goal-radius", type=float, metavar="R",
                    help="goal region: the disc of radius R (map units) around the goal; "
                         "default: the goal's cell")
    pl.add_argument("--robot-radius", type=float, metavar="R",
                    help="a disc robot of radius R (map units); default: a point")
    pl.add_argument("--risk-cell", type=float, metavar="S",
                    help="side of phi's risk cells (map units); default: the robot's diameter, "
                         "one map cell for a point robot")
    pl.add_argument("--unknown", choices=("blocked", "free"), default="blocked",
                    help="unknown cells of a ROS map (default: blocked)")
    pl.add_argument("--random-endpoints", action="store_true",
                    help="draw start and goal from --seed as two connected free cells "
                         "(where the robot of --robot-radius fits)")
    pl.add_argument("--planner",
                    help=f"planner name (default: {DEFAULT_PLANNER}; {CAR_PLANNER} with a "
                         "car-like --motion)")
    pl.add_argument("--objective", choices=choices_of("objective"), help="objective J to report (and, for OMPL planners, to optimise)")
    pl.add_argument("--budget", metavar="N|Ts", type=_budget, help="OMPL planners: iterations (e.g. 2000) or seconds (e.g. 0.5s)")
    pl.add_argument("--seed", type=_seed, default=0, help="planner seed (default 0)")
    pl.add_argument("--connectivity", type=int, choices=choices_of("connectivity"),
                    help="grid planners: 4- or 8-connected moves (default 4)")
    pl.add_argument("--risk", help=f"the risk model: {', '.join(choices_of('risk'))} ('none', "
                                   "length only, for grid planners; default: the planner's own)")
    pl.add_argument("--motion", choices=choices_of("motion"),
                    help="OMPL planners: how the robot moves (default holonomic: a disc "
                         "that turns on the spot)")
    pl.add_argument("--turning-radius", type=float, metavar="R",
                    help="the smallest turning radius of a car-like robot (map units)")
    pl.add_argument("--simplify", action="store_true",
                    help="shortcut the path (never costlier in J, never in collision)")
    pl.add_argument("--spacing", type=float, metavar="D",
                    help="poses at most D apart along the path (map units); default: the "
                         "path's vertices")
    pl.add_argument("--path-out", metavar="FILE",
                    help="write the poses to FILE: .json, .yaml (nav_msgs/Path fields) or .csv")
    pl.add_argument("--json", action="store_true", help="print path, cost, length, risk, plan_time_ms and the poses (frame_id, x, y, yaw) as JSON")
    pl.add_argument("--plot", metavar="OUT.png", help="draw the map, phi and the path")

    exp = sub.add_parser("export-ompl", help="write results as OMPL benchmark logs (Planner Arena)")
    exp.add_argument("dir", help="a folder holding results.sqlite")
    exp.add_argument("out", metavar="OUT.log", help="the log file (one per sweep point when several)")
    exp.add_argument("--scenario", help="only this scenario of the database")

    fig = sub.add_parser("figures", help="draw the figures of DIR/results.sqlite into DIR/figures/")
    fig.add_argument("dir", help="a folder holding results.sqlite")
    fig.add_argument("--no-gif", action="store_true", help="skip the animated trial replay")

    show = sub.add_parser("show-trial", help="replay one stored trial as frames (and a GIF)")
    show.add_argument("dir", help="a folder holding results.sqlite")
    show.add_argument("--planner", required=True, metavar="LABEL", help="the planner's label")
    show.add_argument("--trial", type=_index, required=True, metavar="I", help="trial index")
    show.add_argument("--gif", metavar="OUT.gif", help="also write an animated GIF")
    show.add_argument("--scenario", help="scenario name (default: the first holding the trial)")
    show.add_argument("--point", type=_index, default=0, help="sweep point (default 0)")
    show.add_argument("--out", metavar="OUT.png", help="frames image (default: DIR/figures/trial-...png)")


    scen = sub.add_parser("scen", help="run the problems of a Moving AI .scen file")
    scen.add_argument("scen", metavar="FILE.scen", help="a Moving AI .scen file (version 1)")
    scen.add_argument("--map", metavar="FILE.map",
                      help="the map (default: the one the .scen names, beside it)")
    scen.add_argument("--planner", default="astar", help="any planner name (default astar)")
    scen.add_argument("--connectivity", type=int, choices=choices_of("connectivity"), default=8,
                      help="grid planners' moves (default 8, the benchmark's)")
    scen.add_argument("--budget", metavar="N|Ts", type=_budget,
                      help="OMPL planners: iterations (e.g. 2000) or seconds (e.g. 0.5s)")
    scen.add_argument("--limit", type=_positive_int, metavar="N", help="a seeded sample of N problems")
    scen.add_argument("--seed", type=_seed, default=0, help="the sample's and OMPL's seed (default 0)")
    scen.add_argument("--per-problem", metavar="FILE.csv", help="write one row per problem")
    scen.add_argument("--json", action="store_true", help=f"print {', '.join(SCEN_JSON_KEYS)} as JSON")

    report = sub.add_parser("report", help="render REPRODUCTION.md again from a results folder")
    report.add_argument("dir", help="a folder holding results.sqlite")

    rt = sub.add_parser("readme-tables",
                        help="write docs/results.json and the README's result blocks from DIR")
    rt.add_argument("dir", help="a folder holding results.sqlite (of `srah reproduce`)")
    rt.add_argument("--readme", default="README.md", help="the README to update (default README.md)")
    rt.add_argument("--json", default="docs/results.json",
                    help="the results summary to write (default docs/results.json)")
    rt.add_argument("--only", choices=("continuous", "ours", "paper"),
                    help="rewrite only these blocks (and their part of the summary), from a "
                         "DIR that holds their scenarios (ours: the shut-in block; paper: "
                         "every block but the continuous and shut-in ones)")
    sub.add_parser("ros-node", help="run the ROS 2 planning node srah_planner (the ros extra)",
                   description="Run the ROS 2 node srah_planner: maps from /map, plans at "
                   "/srah_planner/get_plan and on /plan. Everything after ros-node goes to "
                   "ROS, e.g. srah ros-node --ros-args -p planner:=srah -p robot_radius:=0.2 "
                   "(docs/ros.md).")
    pls = sub.add_parser("planners", help="list every planner (plugins included) and its settings")
    pls.add_argument("--markdown", action="store_true",
                     help="print the settings tables of every family (as in docs/planners.md)")
    return parser


def _progress_callback(label: str, quiet: bool):
    state: dict = {}

    def update(n: int, total: int) -> None:
        if "bar" not in state:
            state["bar"] = Progress(total, label, enabled=False if quiet else None)
        state["bar"].update(n)

    def close() -> None:
        if "bar" in state:
            state["bar"].close()

    return update, close


@contextlib.contextmanager
def _trial_runner(args, out_dir: Path):
    """Hold ``out_dir``'s lock and, with --scheduler or --cluster (or $SRAH_SCHEDULER
    without --workers), a Dask client; yield the client (None: the local process pool)."""
    scheduler = args.scheduler
    if scheduler is None and args.cluster is None and args.workers is None:
        scheduler = os.environ.get(SCHEDULER_ENV) or None
        if scheduler is not None:
            try:
                cluster.check_address(scheduler)
            except ValueError as exc:
                raise UsageError(f"${SCHEDULER_ENV}: {exc}") from None
    if scheduler is not None or args.cluster is not None:
        try:
            cluster.require()
        except cluster.DaskMissing:
            flag = "--cluster" if args.cluster is not None else "--scheduler"
            if args.scheduler is None and args.cluster is None:
                flag = f"${SCHEDULER_ENV}"
            raise UsageError(f"{flag} needs Dask: {cluster.INSTALL_HINT}") from None
    with FolderLock(out_dir):
        if scheduler is None and args.cluster is None:
            yield None
            return
        with cluster.open_client(scheduler, args.cluster,
                                 worker_timeout=getattr(args, "worker_timeout",
                                                        cluster.WORKER_TIMEOUT_S)) as client:
            yield client


def _run_one(scenario, out_dir: Path, args, quiet: bool, client=None) -> None:
    update, close = _progress_callback(scenario.name, quiet)
    with ResultStore(out_dir / "results.sqlite") as store:
        try:
            run_scenario(scenario, store, workers=args.workers, client=client,
                         force=args.force, on_progress=update)
        finally:
            close()


def _with_budget(scenario, budget: str):
    """The scenario with every OMPL planner's budget replaced."""
    planners = []
    for entry in scenario.planners:
        if is_continuous(entry["name"]):
            try:
                entry = validate_planner_entry({**entry, "budget": budget})
            except ValueError as exc:
                raise UsageError(f"--budget: {exc}") from None
        planners.append(entry)
    return replace(scenario, planners=planners)


def _cmd_run(args) -> int:
    scenario = load_scenario(args.scenario)
    if args.trials:
        scenario = scenario.with_trials(args.trials)
    if args.budget is not None:
        _ompl_only(args.budget, [e["name"] for e in scenario.planners],
                   f"scenario {scenario.name!r}, which has none")
        scenario = _with_budget(scenario, args.budget)
    out_dir = Path(args.out or os.path.join("results", scenario.name))
    with _trial_runner(args, out_dir) as client:
        _run_one(scenario, out_dir, args, args.quiet or args.json, client)
    with ResultStore(out_dir / "results.sqlite", readonly=True) as store:
        summaries = summarise_scenario(store, scenario.name, trials=scenario.trials)
    if args.json:
        doc = summaries if scenario.sweep_keys else summaries[0]
        print(json.dumps(doc, indent=2))
        return 0
    for s in summaries:
        point = next(p for p in scenario.points if p.params == s["params"])
        print(f"\n{scenario.name}: {format_params(s['params'])}")
        print(planner_table(s))
        unit = unit_name(frame_of(point.world))
        print(length_table(s, unit))
        print(paired_lines(s, unit))
    print(f"\nresults: {out_dir / 'results.sqlite'}")
    return 0


def _cmd_reproduce(args) -> int:
    started = time.perf_counter()
    out_dir = Path(args.out)
    names = (PAPER_SCENARIOS + (CONTINUOUS_SCENARIOS if args.continuous else ())
             + (OURS_SCENARIOS if args.ours else ()))
    scenarios = []
    skipped = {}
    for name in names:
        try:
            scenarios.append(load_scenario(name))
        except ScenarioError as exc:
            if name not in MAP_SCENARIOS:
                raise
            # its maps are not shipped: one line here, and the report says it was skipped
            print(f"skipping {name}: {' '.join(str(exc).split())}", file=sys.stderr)
            skipped[name] = (f"its map files were not found; set {MAP_PATH_ENV} to the "
                             "folder that holds them")
    if args.quick:
        scenarios = [s.with_trials(min(s.trials, QUICK_TRIALS[s.name])) for s in scenarios]
    with _trial_runner(args, out_dir) as client:
        for scenario in scenarios:
            _run_one(scenario, out_dir, args, args.quiet, client)
        with ResultStore(out_dir / "results.sqlite") as store:
            store.set_meta("quick", "1" if args.quick else "0")
            store.set_meta(SKIPPED_META, json.dumps(skipped, sort_keys=True))
        path = write_outputs(out_dir, quick=args.quick, workers=args.workers)
    with ResultStore(out_dir / "results.sqlite") as store:  # for the README's claims
        store.set_meta("reproduce_wall_s", f"{time.perf_counter() - started:.1f}")
        store.set_meta("reproduce_workers", str(args.workers or os.cpu_count() or 1))
    print(f"wrote {path}")
    return 0


def _refuse_empty(dir: str) -> None:
    """Refuse a results database without a stored trial (an empty file included) before
    anything is drawn or reported from it; an empty file is not opened at all."""
    db = Path(dir) / "results.sqlite"
    if not db.is_file():
        return  # the command itself says there is none
    empty = db.stat().st_size == 0
    if not empty:
        with ResultStore(db, readonly=True) as store:
            empty = not any(next(iter(store.trials(n)), None) for n in store.scenario_names())
    if empty:
        raise UsageError(f"{db}: holds no trials yet (run `srah reproduce --out {dir}` or "
                         f"`srah run SCENARIO --out {dir}` first)")


def _cmd_report(args) -> int:
    db = Path(args.dir) / "results.sqlite"
    if not db.is_file():
        raise UsageError(f"{args.dir}: no results.sqlite in this folder")
    _refuse_empty(args.dir)
    with ResultStore(db, readonly=True) as store:
        quick = store.get_meta("quick") == "1"
    print(f"wrote {write_report(args.dir, quick=quick)}")
    return 0


def _cmd_readme_tables(args) -> int:
    try:
        paths = write_readme_tables(args.dir, args.readme, args.json, args.only)
    except (ReadmeError, OSError) as exc:
        raise UsageError(str(exc)) from None
    for path in paths:
        print(f"wrote {path}")
    return 0


def _point(text: str, what: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise UsageError(f"{what} must be X,Y or X,Y,YAW (numbers in the map frame, yaw in "
                         f"radians, e.g. 0.5,0.5), got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise UsageError(f"{what} must be finite, got {text!r}")
    return x, y


def _pose(text: str, what: str) -> tuple[float, ...]:
    """X,Y or X,Y,YAW from the command line."""
    parts = text.split(",")
    if len(parts) != 3:
        return _point(text, what)
    try:
        x, y, yaw = (float(v) for v in parts)
    except ValueError:
        raise UsageError(f"{what} must be X,Y or X,Y,YAW (numbers in the map frame, yaw in "
                         f"radians, e.g. 0.5,0.5,1.57), got {text!r}") from None
    if not all(math.isfinite(v) for v in (x, y, yaw)):
        raise UsageError(f"{what} must be finite, got {text!r}")
    return x, y, yaw


def _checked(value: object, what: str, check: Check) -> object:
    """Option ``what`` normalised by a settings check (None stays None); a UsageError if bad."""
    if value is None:
        return None
    try:
        return check(what, value)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _radius(value: float | None, what: str, *, zero: bool) -> float | None:
    """A radius option (map units), checked as a length setting is (None stays None)."""
    return _checked(value, what, Finite() if zero else Positive())


def _random_map(text: str) -> tuple[int, float, int]:
    try:
        n, rho, seed = text.split(",")
        n, rho, seed = int(n), float(rho), int(seed)
    except ValueError:
        raise UsageError(f"--random must be N,RHO,SEED (e.g. 15,0.2,7), got {text!r}") from None
    n = _checked(n, "--random: N", IntRange(2, MAX_SIZE, "an N x N map takes about N^2 x 50 "
                                                      "bytes while planning"))
    rho = _checked(rho, "--random: RHO", Finite(below=1.0, noun="the obstacle density,"))
    seed = _checked(seed, "--random: SEED", SEED)
    return n, rho, seed


def _world_from_args(args) -> World:
    goal_radius = _radius(args.goal_radius, "--goal-radius", zero=False)
    if args.random_endpoints and (args.start or args.goal):
        raise UsageError("--random-endpoints draws start and goal; give neither --start nor --goal")
    if not args.random_endpoints and not (args.start and args.goal):
        raise UsageError("give --start X,Y and --goal X,Y, or --random-endpoints")
    try:
        if args.random:
            n, rho, seed = _random_map(args.random)
            if args.random_endpoints:
                grid_map = GridMap(random_world(n, rho, seed).blocked)
            else:  # the paper's maps keep the cells of their endpoints free
                start, goal = _pose(args.start, "--start"), _pose(args.goal, "--goal")
                w = random_world(n, rho, seed, start=start[:2], goal=goal[:2],
                                 goal_radius=goal_radius)
                return World(w.blocked, start, goal, goal_radius, w.frame)
        else:
            grid_map = load_map(args.map, unknown_free=args.unknown == "free")
        if args.random_endpoints:
            radius = _radius(args.robot_radius, "--robot-radius", zero=True) or 0.0
            try:  # where the robot fits
                return map_world(grid_map, args.seed, goal_radius=goal_radius,
                                 robot_radius=radius)
            except ValueError as exc:
                raise UsageError(f"--random-endpoints: {exc}") from None
        return World(grid_map.blocked, _pose(args.start, "--start"), _pose(args.goal, "--goal"),
                     goal_radius, grid_map.frame)
    except MapError as exc:
        raise UsageError(str(exc)) from None
    except ValueError as exc:
        raise UsageError(f"--start/--goal: {exc} (points are X,Y in the map frame)") from None


def _plan_keys(args) -> dict:
    """The planner keys the plan command's options set (checked by the registry)."""
    keys = {}
    for option, key in (("connectivity", "connectivity"), ("risk", "risk"),
                        ("motion", "motion")):
        if getattr(args, option) is not None:
            keys[key] = getattr(args, option)
    if args.turning_radius is not None:
        keys["turning_radius"] = _radius(args.turning_radius, "--turning-radius", zero=False)
    return keys


#: The planner of `srah plan` for a car-like --motion when none is named.
CAR_PLANNER = "rrtstar"


def _cmd_plan(args) -> int:
    if args.planner is None:
        args.planner = CAR_PLANNER if args.motion in ("dubins", "reeds-shepp") else DEFAULT_PLANNER
    _ompl_only(args.budget, args.planner)
    if args.plot:
        _output_file(args.plot, "--plot", _image_formats())
    if args.path_out:
        _output_file(args.path_out, "--path-out", list(PATH_FORMATS))
    spacing = _radius(args.spacing, "--spacing", zero=False)
    tolerance = args.goal_yaw_tolerance
    _checked(tolerance, "--goal-yaw-tolerance", YAW_TOLERANCE)  # passed on as given
    world = _world_from_args(args)
    robot_radius = _radius(args.robot_radius, "--robot-radius", zero=True)
    try:
        extra = {} if args.risk_cell is None else {
            "risk_cell": _radius(args.risk_cell, "--risk-cell", zero=False)}
        result = plan(world, planner=args.planner, objective=args.objective,
                      budget=args.budget, seed=args.seed, robot_radius=robot_radius,
                      goal_yaw_tolerance=tolerance, simplify=args.simplify, spacing=spacing,
                      **extra, **_plan_keys(args))
    except ValueError as exc:
        raise UsageError(f"{exc}") from None
    if args.path_out:
        if result.poses is None:
            print(f"--path-out {args.path_out}: not written, there is no path", file=sys.stderr)
        else:
            try:
                write_poses(result.poses, args.path_out, result.frame_id)
            except OSError as exc:
                raise UsageError(f"--path-out {_os_error(exc)}") from None
    if args.plot:
        from srah_ompl.analysis.figures.plan_plot import (  # matplotlib loads only for drawing
            plot_plan,
        )

        plot_plan(world, result, args.plot, title=f"{args.planner} ({result.objective})")
    if args.json:
        print(json.dumps(result.to_json()))
    elif result.path is None:
        why = ("the planner's budget ran out (a path exists: try a larger --budget)"
               if result.failure == "budget_exhausted" else "no path exists")
        print(f"{args.planner}: no path: {why} ({result.plan_time_ms:.3f} ms)")
    else:
        u = result.unit
        print(f"{args.planner}: cost J ({result.objective}) {result.cost:.4f} {u}, length "
              f"{result.length:.4f} {u}, risk {result.risk:.4f} {u}, {len(result.path)} points, "
              f"{result.plan_time_ms:.3f} ms")
        print("path (x, y): " + " ".join(f"({x:.4f}, {y:.4f})" for x, y in result.path))
    return 0 if result.path is not None else EXIT_FAILED


def _cmd_export_ompl(args) -> int:
    _output_file(args.out, "the log file")
    try:
        paths = export_ompl(args.dir, args.out, scenario=args.scenario)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    for path in paths:
        print(f"wrote {path}")
    print("turn them into a Planner Arena database with: ompl_benchmark_statistics "
          + " ".join(str(p) for p in paths) + " -d benchmark.db")
    return 0


def _cmd_figures(args) -> int:
    from srah_ompl.analysis.figures.commands import (
        figures_command,  # matplotlib loads only for drawing
    )

    _refuse_empty(args.dir)
    try:
        paths = figures_command(args.dir, gif=not args.no_gif)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    print(f"wrote {len(paths)} files to {Path(args.dir) / 'figures'}")
    return 0


def _cmd_show_trial(args) -> int:
    from srah_ompl.analysis.figures.commands import (
        show_trial_command,  # matplotlib loads only for drawing
    )

    if args.out:
        _output_file(args.out, "--out", _image_formats(), make_parent=True)
    if args.gif:
        _output_file(args.gif, "--gif", ["gif"], make_parent=True)
    try:
        paths = show_trial_command(args.dir, args.planner, args.trial, gif=args.gif,
                                   scenario=args.scenario, out=args.out, point=args.point)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    for path in paths:
        print(f"wrote {path}")
    return 0


def _fmt(v, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def _cmd_scen(args) -> int:
    _ompl_only(args.budget, args.planner)
    if args.per_problem:
        _output_file(args.per_problem, "--per-problem")
    try:
        report = run_scen(args.scen, args.map, args.planner, args.connectivity, args.limit,
                          args.seed, budget=args.budget)
    except (MapError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    if args.per_problem:
        write_per_problem(report, args.per_problem)
    if args.json:
        print(json.dumps({k: report[k] for k in SCEN_JSON_KEYS}))
        return 0
    print(f"{report['scen']}: {report['planner']}, {report['connectivity']}-connected")
    print(f"  solved {report['solved']} / {report['n']}, matching the optimum to the printed "
          f"precision: {report['within_tolerance']}")
    if not report["optima_comparable"]:
        print("  the file's optimal lengths are for 8-connected moves: no error against them "
              "is reported for --connectivity 4")
    if report["max_abs_error"] is not None:
        print(f"  max |cost - optimal| {report['max_abs_error']:.3g}")
    if report["mean_ratio"] is not None:
        print(f"  mean length / optimal {report['mean_ratio']:.4f}")
    if report["risk_reduction"] is not None:
        print(f"  risk exposure {report['risk_exposure']:.1f} vs A* {report['astar_risk_exposure']:.1f}"
              f" ({100 * report['risk_reduction']:.1f}% less)")
    print(f"  time per query: median {_fmt(report['median_ms'], '.3f')} ms, "
          f"p95 {_fmt(report['p95_ms'], '.3f')} ms")
    if args.per_problem:
        print(f"  per problem: {args.per_problem}")
    return 0


class Terminated(KeyboardInterrupt):
    """SIGTERM arrived: handled as Ctrl-C is (stop the workers, keep what is stored)."""


_terminated: list[int] = []  # the SIGTERMs received by this process


def _on_sigterm(signum, frame) -> None:
    _terminated.append(signum)
    raise Terminated


@contextlib.contextmanager
def _sigterm_as_interrupt():
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:  # not the main thread, where signals cannot be handled
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


_POINT_FLAGS = ("--start", "--goal")
_NEGATIVE = re.compile(r"-[\d.]")


def join_negative_points(argv: list[str], flags: tuple[str, ...] = _POINT_FLAGS) -> list[str]:
    """``--start -1.8,-0.5`` as ``--start=-1.8,-0.5``, for any argparse parser.

    argparse reads a value that starts with a minus sign, and is not a plain number, as an
    option, though map-frame coordinates are often negative. Each of ``flags``, or an
    abbreviation of it that argparse would accept (``--sta``), is joined to a following
    value that starts with ``-`` and a digit or a point.

    Examples
    --------
    >>> join_negative_points(["plan", "--sta", "-1.8,-0.5", "--goal", "1,2", "--json"])
    ['plan', '--sta=-1.8,-0.5', '--goal', '1,2', '--json']
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        arg = argv[i]
        is_flag = arg.startswith("--") and len(arg) > 2 and any(f.startswith(arg) for f in flags)
        if is_flag and i + 1 < len(argv) and _NEGATIVE.match(argv[i + 1]):
            out.append(f"{arg}={argv[i + 1]}")
            i += 2
            continue
        out.append(arg)
        i += 1
    return out


def _cmd_planners(args) -> int:
    if args.markdown:
        print(settings_markdown(), end="")
        return 0
    for name in planner_names():
        s = spec(name)
        print(f"{name:<18} {s.family:<10} {s.objective:<7} {s.doc}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `srah` command; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["ros-node"] and not set(argv[1:2]) & {"-h", "--help"}:
        from srah_ompl.ros.node import main as ros_node  # ROS arguments are not ours to parse
        return ros_node(argv[1:])
    argv = join_negative_points(argv)
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error already printed
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    handler = {"run": _cmd_run, "reproduce": _cmd_reproduce, "report": _cmd_report,
               "plan": _cmd_plan, "export-ompl": _cmd_export_ompl, "figures": _cmd_figures,
               "show-trial": _cmd_show_trial, "scen": _cmd_scen,
               "readme-tables": _cmd_readme_tables, "planners": _cmd_planners}[args.command]
    _terminated.clear()
    interrupted = ("srah: interrupted; finished trials are saved, run the same command again "
                   "to resume")
    try:
        with _sigterm_as_interrupt():
            return handler(args)
    except (ScenarioError, UsageError, FolderBusy, StoreError) as exc:
        print(f"srah: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:  # a file that cannot be read or written
        print(f"srah: error: {_os_error(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(interrupted, file=sys.stderr)
        return 143 if _terminated else 130
    except BrokenProcessPool:
        if _terminated:  # a SIGTERM to the whole process group ended the workers first
            print(interrupted, file=sys.stderr)
            return 143
        print("srah: error: a worker process died (a crash in native code, such as an OMPL "
              "planner); finished trials are saved. Run the same command again to resume, or "
              "with --workers 1 to see where it crashes", file=sys.stderr)
        return EXIT_FAILED
    except TrialsFailed as exc:
        print(f"srah: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except cluster.ClusterError as exc:
        print(f"srah: error: {exc}", file=sys.stderr)
        return EXIT_FAILED


def run() -> None:
    """The `srah` executable: :func:`main`, then exit with its code.

    After an interrupt (Ctrl-C, SIGTERM) the workers have been killed and every finished
    trial is committed; the process then ends at once (``os._exit``), because a process
    pool whose workers were killed can leave a thread that the interpreter would wait for
    at exit.
    """
    code = main()
    if code in (130, 143):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":
    run()
