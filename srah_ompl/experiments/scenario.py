"""Scenario files (TOML): world, dynamics, planners, trials and seed; lists make sweeps."""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import math
import os
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

from srah_ompl.base import limits
from srah_ompl.base.files import read_regular, read_text
from srah_ompl.base.geometry import UNIT_FRAME, MapFrame, cell_centre, cell_of
from srah_ompl.base.names import check_file_name
from srah_ompl.base.planner import YAW_TOLERANCE
from srah_ompl.base.settings import Boolean, Check, Choice, Finite, Integer, Positive
from srah_ompl.planners.registry import (
    PLANNERS,
    planner_names,
    validate_planner_entry,
)
from srah_ompl.base.units import INVERSE_LENGTH_KEYS, LENGTH_KEYS, unit_name
from srah_ompl.experiments import guards
from srah_ompl.sim.dynamics import CHECKS as DYNAMICS_CHECKS
from srah_ompl.sim.dynamics import PHYSICAL, Dynamics
from srah_ompl.worlds.map_input import MapError
from srah_ompl.worlds.map_world import cached_map, map_world
from srah_ompl.worlds.world import MAX_SIZE, World

__all__ = [
    "Scenario", "ScenarioPoint", "WorldSpec", "ScenarioError", "load_scenario",
    "parse_scenario", "bundled_scenarios", "resolve_scenario_path",
]


class ScenarioError(ValueError):
    """A scenario file, or a value in it, is wrong; the message names the file and key."""


#: The most trials a scenario may ask for (per point and planner). Each trial is one row of
#: about 0.5 to 2 KB in results.sqlite (its path and events as JSON), so 10^7 trials of one
#: planner take 5 to 20 GB of disk, and the run keeps a set of the stored trials (about
#: 200 bytes each, 2 GB) in memory; at a few ms per trial it would run for days.
MAX_TRIALS = limits.MAX_TRIALS
MAX_SEED = limits.MAX_SEED


def check_trials(source: str, trials: Any, seed: Any) -> None:
    """Refuse a trial count or base seed out of range (before any trial runs)."""
    _checked(source, "", Integer(1), "trials", trials)
    if trials > MAX_TRIALS:
        raise ScenarioError(f"{source}: trials = {trials} is too many: at most {MAX_TRIALS:,} "
                            "(each trial is a stored row of up to 2 KB, per planner and point)")
    _checked(source, "", Integer(0), "seed", seed)
    if seed + trials - 1 > MAX_SEED:
        raise ScenarioError(f"{source}: seed + trials - 1 = {seed + trials - 1} does not fit in "
                            f"a 64-bit seed (at most 2^63 - 1 = {MAX_SEED}); use a smaller seed")


@dataclass(frozen=True)
class WorldSpec:
    """How each trial's world is drawn (the trial seed supplies the randomness).

    Either a random N x N map (``size``, ``density``, ``obstacles``) or a map file
    (``map``: its resolved path; ``map_digest``: the SHA-256 of its bytes, so that results
    of a changed file are never mixed with old ones). ``endpoints = "random"`` draws start
    and goal per trial from the seed as two connected free cells of the map. ``start`` and
    ``goal`` are points (x, y) in the map frame (None: the default, or drawn);
    ``goal_radius`` (map units) makes the goal region a disc, None the goal's cell.
    ``start_yaw`` and ``goal_yaw`` (radians, from ``start = [x, y, yaw]``) are headings;
    ``goal_yaw_tolerance`` (radians) how close to the goal yaw a path ends (None: 0.1).
    They enter the spec of a trial only when set, so older results keep their keys.
    """

    size: int = 15
    density: float = 0.2
    obstacles: str = "bernoulli"
    start: tuple[float, float] | None = None
    goal: tuple[float, float] | None = None
    goal_radius: float | None = None
    map: str | None = None
    map_digest: str | None = None
    endpoints: str = "fixed"
    unknown_free: bool = False
    #: Random endpoints are drawn where a disc of this radius (map units) fits: the largest
    #: robot of the scenario's planners.
    robot_radius: float = 0.0
    start_yaw: float | None = None
    goal_yaw: float | None = None
    goal_yaw_tolerance: float | None = None


@dataclass(frozen=True)
class ScenarioPoint:
    """One point of a sweep: fixed world, dynamics and time limit."""

    index: int
    params: dict[str, Any]
    world: WorldSpec
    dynamics: Dynamics
    t_max: int
    independent_maps: bool = False

    def spec(self, seed: int) -> dict[str, Any]:
        """Everything a trial's outcome depends on apart from the planner and trial index.

        ``independent_maps`` appears only when true, so the specs of scenarios without it
        (and the results stored under them) stay as they were.
        """
        world = dict(self.world.__dict__)
        for key in ("start_yaw", "goal_yaw", "goal_yaw_tolerance"):
            if world[key] is None:
                del world[key]
        if world["map"] is None:
            for key in ("map", "map_digest", "endpoints", "unknown_free"):
                del world[key]
        if not world["robot_radius"]:  # absent unless set, as stored before it existed
            del world["robot_radius"]
        out = {"world": world, "dynamics": self.dynamics.spec(), "t_max": self.t_max,
               "seed": seed}
        if self.independent_maps:
            out["independent_maps"] = True
        return out


@dataclass(frozen=True)
class Scenario:
    """A parsed, validated scenario; trial i of every point uses seed ``seed + i``.

    ``replications`` K repeats every trial over K independent dynamic-obstacle event streams
    (stream 0 is the unreplicated experiment): trial i of stream k draws its events from
    :func:`~srah_ompl.sim.events.stream_seed` ``(seed + i, k)``, and its map from ``seed + i``,
    or from the same stream seed when ``independent_maps`` is true.
    """

    name: str
    description: str
    trials: int
    seed: int
    planners: list[dict[str, Any]]
    points: list[ScenarioPoint]
    source: str = ""
    sweep_keys: tuple[str, ...] = field(default=())
    replications: int = 1
    independent_maps: bool = False
    #: Trials of the planners whose entry sets its own ``trials`` (by label); the others
    #: run ``trials``. Trial i is the same trial for every planner, so planners with fewer
    #: trials are paired with the others on their first ones.
    planner_trials: dict[str, int] = field(default_factory=dict)

    def with_trials(self, trials: int) -> "Scenario":
        """The scenario with ``trials`` trials of every planner (own counts dropped)."""
        check_trials(self.source or self.name, trials, self.seed)
        _check_run_size(self.source or self.name, trials, self.replications, len(self.points),
                        len(self.planners))
        return replace(self, trials=trials, planner_trials={})

    def trials_of(self, label: str) -> int:
        """How many trials the planner ``label`` runs."""
        return self.planner_trials.get(label, self.trials)

    def with_replications(self, replications: int) -> "Scenario":
        _check_replications(self.source or self.name, replications)
        _check_run_size(self.source or self.name, self.trials, replications, len(self.points),
                        len(self.planners))
        return replace(self, replications=replications)


def _checked(source: str, where: str, check: Check, key: str, value: Any) -> Any:
    """``value`` of ``key`` normalised by a settings check (:mod:`srah_ompl.base.settings`);
    its ValueError names the file and the table ``where`` ("[world] ", or "")."""
    try:
        return check(key, value)
    except ValueError as exc:
        raise ScenarioError(f"{source}: {where}{exc}") from None


def _guarded(source: str, check, *args) -> None:
    """Run a check of :mod:`srah_ompl.experiments.guards`; its ValueError names the file."""
    try:
        check(*args)
    except ValueError as exc:
        raise ScenarioError(f"{source}: {exc}") from None


def _check_run_size(source: str, trials: int, replications: int, points: int,
                    planners: int) -> None:
    _guarded(source, guards.check_run_size, trials, replications, points, planners)


def _check_replications(source: str, replications: Any) -> None:
    _checked(source, "", Integer(1), "replications", replications)
    _guarded(source, guards.check_replications, replications)


_TOP_KEYS = ("name", "description", "trials", "seed", "t_max", "replications",
             "independent_maps", "world", "dynamics", "planners", "length_unit")
_WORLD_KEYS = ("size", "density", "obstacles", "start", "goal", "start_cell", "goal_cell",
               "goal_radius", "map", "endpoints", "unknown_free", "unknown",
               "goal_yaw_tolerance")
_POINT_KEYS = ("start", "goal", "start_cell", "goal_cell")

#: Folders searched for a relative ``world.map`` after the scenario file's own folder.
MAP_PATH_ENV = "SRAH_MAP_PATH"
_DYNAMICS_KEYS = ("p_dyn", "neighbourhood", "persistent", "goal_exempt", "timing", "speed",
                  "obstacle_radius", "spawn_distance")


def _unknown(source: str, key: str, where: str, valid) -> ScenarioError:
    near = difflib.get_close_matches(key, list(valid), n=1, cutoff=0.5)
    hint = f"; did you mean {near[0]!r}?" if near else f"; valid keys: {', '.join(valid)}"
    return ScenarioError(f"{source}: unknown key {key!r} in {where}{hint}")


def _check_keys(source: str, table: dict, where: str, valid) -> None:
    for key in table:
        if key not in valid:
            raise _unknown(source, key, where, valid)


#: A length key's check (map units: metres on a ROS map, cells on a grid map).
_LENGTH = Positive("map units")


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _cell(source: str, where: str, v: Any) -> tuple[int, int]:
    if not (isinstance(v, list) and len(v) == 2 and all(_is_int(x) for x in v)):
        raise ScenarioError(f"{source}: {where} must be a [row, col] pair of integers, got {v!r}")
    return (v[0], v[1])


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _xy(source: str, key: str, v: Any) -> tuple[float, float]:
    if not (isinstance(v, list) and len(v) == 2 and all(_is_number(x) for x in v)):
        raise ScenarioError(f"{source}: [world] {key} must be a point [x, y] in the map frame, "
                            f"got {v!r}")
    if all(_is_int(x) for x in v):
        raise ScenarioError(
            f"{source}: [world] {key} = {v} reads as a cell index (row, col), which {key} no "
            f"longer takes: points are (x, y) in the map frame. Write {key}_cell = {v} for the "
            f"cell (row, col), or {key} = [{v[1]}.5, {v[0]}.5] for its centre as a point")
    if not all(math.isfinite(x) for x in v):
        raise ScenarioError(f"{source}: [world] {key} must be finite, got {v!r}")
    return (float(v[0]), float(v[1]))


def _endpoints(source: str, values: dict[str, Any], shape: tuple[int, int],
               frame: MapFrame) -> dict[str, tuple[float, float] | None]:
    """The start and goal points (map frame) a [world] table gives, as points or cells."""
    h, w = shape
    out: dict[str, tuple[float, float] | None] = {"start": None, "goal": None}
    for key in out:
        if key in values and f"{key}_cell" in values:
            raise ScenarioError(f"{source}: [world] give {key} (a point) or {key}_cell (a cell), "
                                "not both")
        if f"{key}_cell" in values:
            cell = _cell(source, f"[world] {key}_cell", values[f"{key}_cell"])
            if not (0 <= cell[0] < h and 0 <= cell[1] < w):
                raise ScenarioError(f"{source}: [world] {key}_cell {list(cell)} is outside the "
                                    f"{h}x{w} map")
            out[key] = frame.to_map(*cell_centre(cell))
        elif key in values:
            out[key] = _xy(source, key, values[key])
    return out


def _goal_radius(source: str, values: dict[str, Any]) -> float | None:
    r = values.get("goal_radius")
    return None if r is None else _checked(source, "[world] ", _LENGTH, "goal_radius", r)


def map_candidates(name: str, first: Path | None = None) -> list[Path]:
    """Where a relative map file ``name`` is looked for: in ``first`` (e.g. the scenario
    file's folder), then in each folder of SRAH_MAP_PATH (os.pathsep-separated)."""
    path = Path(name).expanduser()
    if path.is_absolute():
        return [path]
    folders = ([first] if first is not None else []) + [
        Path(d) for d in os.environ.get(MAP_PATH_ENV, "").split(os.pathsep) if d]
    return [folder / path for folder in folders]


def resolve_map_path(source: str, name: str) -> Path:
    """A map file named in a scenario, found as :func:`map_candidates` says."""
    candidates = map_candidates(name, Path(source).parent)
    for candidate in candidates:
        if candidate.is_file():
            return candidate.resolve()
    where = ", ".join(str(c) for c in candidates)
    raise ScenarioError(f"{source}: [world] map {name!r} not found (looked for {where}; "
                        f"set {MAP_PATH_ENV} to the folder holding your maps)")


def _map_world(source: str, values: dict[str, Any]) -> WorldSpec:
    for key in ("size", "density", "obstacles"):
        if key in values:
            raise ScenarioError(f"{source}: [world] {key} does not apply to a map file; "
                                "remove it or remove map")
    if not isinstance(values["map"], str):
        raise ScenarioError(f"{source}: [world] map must be a file path, got {values['map']!r}")
    endpoints = values.get("endpoints", "fixed")
    _checked(source, "[world] ", Choice("fixed", "random", either=True), "endpoints", endpoints)
    unknown_free = values.get("unknown_free", False)
    _checked(source, "[world] ", Boolean(), "unknown_free", unknown_free)
    if "unknown" in values:  # Nav2's allow_unknown, per map: "blocked" (default) or "free"
        if "unknown_free" in values:
            raise ScenarioError(f"{source}: [world] give unknown or unknown_free, not both")
        if values["unknown"] not in ("blocked", "free"):
            raise ScenarioError(f"{source}: [world] unknown must be \"blocked\" or \"free\", "
                                f"got {values['unknown']!r}")
        unknown_free = values["unknown"] == "free"
    path = resolve_map_path(source, values["map"])
    try:
        grid_map = cached_map(path, unknown_free=unknown_free)
    except MapError as exc:
        raise ScenarioError(f"{source}: [world] map: {exc}") from None
    ends = _endpoints(source, values, grid_map.shape, grid_map.frame)
    goal_radius = _goal_radius(source, values)
    _guarded(f"{source}: [world]", guards.check_goal_radius, goal_radius, grid_map.shape,
             grid_map.frame.resolution)
    if endpoints == "fixed":
        for key in ends:
            if ends[key] is None:
                raise ScenarioError(f"{source}: [world] {key} (or {key}_cell) is needed with a "
                                    "map file, or set endpoints = \"random\"")
        try:
            World(grid_map.blocked, ends["start"], ends["goal"], goal_radius, grid_map.frame)
        except ValueError as exc:
            raise ScenarioError(f"{source}: [world] {exc} on the map {path.name}") from None
    elif ends["start"] is not None and ends["goal"] is not None:
        raise ScenarioError(f"{source}: [world] endpoints = \"random\" draws start and goal; "
                            "give at most one of them")
    else:
        try:  # a map with no two connected free cells has nothing to draw
            map_world(grid_map, 0, start=ends["start"], goal=ends["goal"])
        except ValueError as exc:
            raise ScenarioError(f"{source}: [world] endpoints = \"random\" on the map "
                                f"{path.name}: {exc}") from None
    try:
        digest = hashlib.sha256(read_regular(path, limits.MAX_DATA_BYTES)).hexdigest()
    except OSError as exc:
        raise ScenarioError(f"{source}: [world] map: {exc.filename}: {exc.strerror}") from None
    return WorldSpec(grid_map.shape[1], 0.0, "file", ends["start"], ends["goal"], goal_radius,
                     str(path), digest, endpoints, unknown_free)


def _headings(source: str, values: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """The [world] table without the yaws of ``start = [x, y, yaw]`` and ``goal``, and the
    yaw keys of :class:`WorldSpec` they give."""
    values = dict(values)
    out: dict[str, Any] = {}
    for key in ("start", "goal"):
        v = values.get(key)
        if isinstance(v, list) and len(v) == 3:
            if not (all(_is_number(x) for x in v) and math.isfinite(v[2])):
                raise ScenarioError(f"{source}: [world] {key} must be a point [x, y] or a pose "
                                    f"[x, y, yaw] (yaw in radians) of finite numbers, got {v!r}")
            values[key] = [float(v[0]), float(v[1])]
            out[f"{key}_yaw"] = float(v[2])
    if "goal_yaw_tolerance" in values:
        out["goal_yaw_tolerance"] = _checked(source, "[world] ", YAW_TOLERANCE,
                                             "goal_yaw_tolerance",
                                             values.pop("goal_yaw_tolerance"))
    return values, out


def _world(source: str, values: dict[str, Any]) -> WorldSpec:
    values, headings = _headings(source, values)
    return replace(_world_points(source, values), **headings)


def _world_points(source: str, values: dict[str, Any]) -> WorldSpec:
    if "map" in values:
        return _map_world(source, values)
    for key in ("endpoints", "unknown_free", "unknown"):
        if key in values:
            raise ScenarioError(f"{source}: [world] {key} needs a map file (world.map)")
    size = values.get("size", 15)
    _checked(source, "[world] ", Integer(2), "size", size)
    if size > MAX_SIZE:
        raise ScenarioError(f"{source}: [world] size {size} is too large: at most {MAX_SIZE} "
                            "(an N x N map takes about N^2 x 50 bytes while planning)")
    density = values.get("density", 0.2)
    density = _checked(source, "[world] ", Finite(0.0, below=1.0, noun=""), "density", density)
    obstacles = values.get("obstacles", "bernoulli")
    _checked(source, "[world] ", Choice("bernoulli", "exact", either=True), "obstacles",
             obstacles)
    ends = _endpoints(source, values, (size, size), UNIT_FRAME)
    goal_radius = _goal_radius(source, values)
    for key in ends:
        p = ends[key]
        if p is not None and not (0 <= p[0] <= size and 0 <= p[1] <= size):
            raise ScenarioError(f"{source}: [world] {key} {list(p)} is outside the "
                                f"{size}x{size} map")
    start = ends["start"] or (0.5, 0.5)
    goal = ends["goal"] or (size - 0.5, size - 0.5)
    _guarded(f"{source}: [world]", guards.check_goal_radius, goal_radius, (size, size), 1.0,
             start, goal)
    if cell_of(*start, size, size) == cell_of(*goal, size, size) and goal_radius is None:
        raise ScenarioError(f"{source}: [world] start and goal are in the same cell")
    return WorldSpec(size, float(density), obstacles, ends["start"], ends["goal"], goal_radius)


def _dynamics(source: str, values: dict[str, Any]) -> Dynamics:
    p = values.get("p_dyn", 0.06)
    where = "[dynamics] "
    p = _checked(source, where, DYNAMICS_CHECKS["p_dyn"], "p_dyn", p)
    hood = values.get("neighbourhood", 8)
    _checked(source, where, DYNAMICS_CHECKS["neighbourhood"], "neighbourhood", hood)
    for key in ("persistent", "goal_exempt"):
        if key in values:
            _checked(source, where, Boolean(), key, values[key])
    timing = values.get("timing", "before")
    _checked(source, where, DYNAMICS_CHECKS["timing"], "timing", timing)
    physical = {}
    for key in PHYSICAL:  # map units (metres on a ROS map)
        v = values.get(key)
        physical[key] = None if v is None else _checked(source, where, _LENGTH, key, v)
    if (physical["obstacle_radius"] is None) != (physical["spawn_distance"] is None):
        raise ScenarioError(f"{source}: [dynamics] obstacle_radius and spawn_distance go "
                            "together: give both (discs near the robot) or neither (the "
                            "paper's one-cell events)")
    return Dynamics(float(p), hood, values.get("persistent", True),
                    values.get("goal_exempt", True), timing, **physical)


def _sweep(table: dict[str, Any], keys, cell_keys=()) -> dict[str, list]:
    """Split a table into the values that are lists (a sweep) and the rest."""
    out = {}
    for key in keys:
        if key not in table:
            continue
        v = table[key]
        is_list = isinstance(v, list) and (key not in cell_keys or (v and isinstance(v[0], list)))
        out[key] = v if is_list else [v]
    return out


def parse_scenario(doc: dict[str, Any], source: str = "<scenario>") -> Scenario:
    """Validate a scenario document (the parsed TOML) and expand its sweep."""
    _check_keys(source, doc, "the top level", _TOP_KEYS)
    world = doc.get("world", {})
    dynamics = doc.get("dynamics", {})
    for where, table, valid in (("[world]", world, _WORLD_KEYS), ("[dynamics]", dynamics, _DYNAMICS_KEYS)):
        if not isinstance(table, dict):
            raise ScenarioError(f"{source}: {where} must be a table")
        _check_keys(source, table, where, valid)
    name = doc.get("name", Path(source).stem)
    try:
        check_file_name("name", name)  # it names the results folder, results/<name>
    except ValueError as exc:
        hint = "" if "name" in doc else " (the file name's stem; set name = \"...\")"
        raise ScenarioError(f"{source}: {exc}{hint}") from None
    trials = doc.get("trials", 200)
    seed = doc.get("seed", 0)
    check_trials(source, trials, seed)
    replications = doc.get("replications", 1)
    _check_replications(source, replications)
    independent_maps = doc.get("independent_maps", False)
    _checked(source, "", Boolean(), "independent_maps", independent_maps)

    axes: list[tuple[str, str, list]] = []  # (table, key, values)
    for key, values in _sweep(doc, ("t_max",)).items():
        axes.append(("", key, values))
    for key, values in _sweep(world, _WORLD_KEYS, _POINT_KEYS).items():
        axes.append(("world", key, values))
    for key, values in _sweep(dynamics, _DYNAMICS_KEYS).items():
        axes.append(("dynamics", key, values))
    for table, key, values in axes:
        if not values:
            raise ScenarioError(f"{source}: {key} is an empty list; a sweep needs at least one value")
    sweep_keys = tuple(key for _, key, values in axes if len(values) > 1)
    _guarded(source, guards.check_sweep, axes)
    entries = doc.get("planners")
    if isinstance(entries, list):
        _check_run_size(source, trials, replications, guards.sweep_points(axes), len(entries))

    points = []
    for index, combo in enumerate(itertools.product(*(values for _, _, values in axes))):
        chosen = {"": {}, "world": {}, "dynamics": {}}
        for (table, key, _), value in zip(axes, combo):
            chosen[table][key] = value
        t_max = chosen[""].get("t_max", 300)
        _checked(source, "", Integer(1), "t_max", t_max)
        params = {key: value for (table, key, _), value in zip(axes, combo) if key in sweep_keys}
        points.append(ScenarioPoint(index, params, _world(source, chosen["world"]),
                                    _dynamics(source, chosen["dynamics"]), t_max,
                                    independent_maps))

    entries = doc.get("planners")
    if not isinstance(entries, list) or not entries:
        raise ScenarioError(
            f"{source}: planners must be a non-empty array of tables ([[planners]]), "
            f"each with a name among {', '.join(planner_names())}"
        )
    planners, labels, planner_trials = [], set(), {}
    for i, entry in enumerate(entries):
        where = f"planners[{i}]"
        if not isinstance(entry, dict):
            raise ScenarioError(f"{source}: {where} must be a table")
        own_trials = None
        if "trials" in entry:  # a planner's own trial count, not a planner parameter
            entry = dict(entry)
            own_trials = entry.pop("trials")
            check_trials(f"{source}: {where}", own_trials, seed)
            if own_trials > trials:
                raise ScenarioError(f"{source}: {where}: trials = {own_trials} is more than "
                                    f"the scenario's trials = {trials}; a planner may run "
                                    "fewer trials, not more")
        try:
            entry = validate_planner_entry(entry)
        except ValueError as exc:
            raise ScenarioError(f"{source}: {where}: {exc}") from None
        if entry["label"] in labels:
            raise ScenarioError(
                f"{source}: {where}: label {entry['label']!r} is used twice; give each entry its own label"
            )
        labels.add(entry["label"])
        if own_trials is not None:
            planner_trials[entry["label"]] = own_trials
        if PLANNERS[entry["name"]].family == "oracle":
            for p in points:
                if not p.dynamics.persistent or p.dynamics.timing != "before":
                    raise ScenarioError(f"{source}: {where}: the clairvoyant planner needs "
                                        "persistent obstacles drawn before the move "
                                        "([dynamics] persistent = true, timing = \"before\")")
        planners.append(entry)
    _check_length_unit(source, doc.get("length_unit"), points, planners)
    for p in points:
        shape, resolution = _map_extent(p.world)
        for i, entry in enumerate(planners):
            try:
                guards.check_planner_on_map(entry, shape, resolution)
            except ValueError as exc:
                at = f" at the sweep point {p.params}" if p.params else ""
                raise ScenarioError(f"{source}: planners[{i}]: {exc}{at}") from None
    robot = max(float(e.get("robot_radius", 0.0)) for e in planners)
    if robot > 0:
        points = [replace(p, world=replace(p.world, robot_radius=robot))
                  if p.world.endpoints == "random" else p for p in points]
    return Scenario(name, str(doc.get("description", "")), trials, seed, planners, points,
                    source, sweep_keys, replications, independent_maps, planner_trials)


def _check_length_unit(source: str, unit: Any, points: list[ScenarioPoint],
                       planners: list[dict[str, Any]]) -> None:
    """Planner lengths are in map units. ``length_unit`` ("m" or "cells") says so; it must
    match the map, and it is required when planners give lengths on a map in metres, whose
    lengths were read in cells before (such a file would now mean something else)."""
    if unit is not None and unit not in ("m", "cells"):
        raise ScenarioError(f"{source}: length_unit must be \"m\" or \"cells\", got {unit!r}")
    for p in points:
        if p.world.map is None:
            frame = UNIT_FRAME
        else:
            frame = cached_map(p.world.map, unknown_free=p.world.unknown_free).frame
        own = unit_name(frame)
        where = Path(p.world.map).name if p.world.map else "a random map"
        if unit is not None and unit != own:
            raise ScenarioError(f"{source}: length_unit = {unit!r} but lengths on {where} are "
                                f"in {own}")
        if unit is not None or own == "cells":
            continue
        for i, entry in enumerate(planners):
            for key in LENGTH_KEYS + INVERSE_LENGTH_KEYS:
                if key in entry:
                    v, res = entry[key], frame.resolution
                    now = v / res if key in INVERSE_LENGTH_KEYS else v * res
                    per = "per metre" if key in INVERSE_LENGTH_KEYS else "metres"
                    raise ScenarioError(
                        f"{source}: planners[{i}]: {key} = {v!r} was read in cells; lengths "
                        f"are now in map units ({per} on {where}, whose cells are {res:g} m): "
                        f"write {key} = {now:g} to keep its meaning, and add "
                        f"length_unit = \"m\" at the top of the file")


def _map_extent(world: WorldSpec) -> tuple[tuple[int, int], float]:
    """The shape (cells) and resolution (map units per cell) of a point's maps."""
    if world.map is None:
        return (world.size, world.size), 1.0
    grid_map = cached_map(world.map, unknown_free=world.unknown_free)
    return grid_map.shape, grid_map.frame.resolution


def bundled_scenarios() -> dict[str, Any]:
    """The scenario files that ship with the package, by name (file stem)."""
    try:
        folder = resources.files("srah_ompl.scenarios")  # an installed package
    except ModuleNotFoundError:
        folder = Path(__file__).resolve().parents[2] / "scenarios"  # a source checkout
        if not folder.is_dir():
            return {}
    return {p.name[:-5]: p for p in folder.iterdir() if p.name.endswith(".toml")}


def resolve_scenario_path(name_or_path: str):
    """A scenario file path, or the name of a bundled scenario (e.g. ``paper-table1``)."""
    path = Path(name_or_path)
    if path.exists():
        return path
    bundled = bundled_scenarios()
    if name_or_path in bundled:
        return bundled[name_or_path]
    near = difflib.get_close_matches(name_or_path, list(bundled), n=1)
    hint = f"; did you mean {near[0]!r}?" if near else f"; bundled scenarios: {', '.join(sorted(bundled))}"
    raise ScenarioError(f"{name_or_path}: no such scenario file{hint}")


def load_scenario(name_or_path: str) -> Scenario:
    """Read, validate and expand a scenario file (or a bundled scenario by name)."""
    path = resolve_scenario_path(name_or_path)
    try:
        doc = tomllib.loads(read_text(path, limits.MAX_TEXT_BYTES))
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{name_or_path}: not valid TOML: {exc}") from None
    except OSError as exc:
        raise ScenarioError(f"{name_or_path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{name_or_path}: cannot read: {exc}") from None
    except RecursionError:
        raise ScenarioError(f"{name_or_path}: not valid TOML: lists or tables nested more than "
                            f"{limits.MAX_NESTING} deep") from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise ScenarioError(f"{name_or_path}: not valid TOML: {limits.shown(str(exc), 100)}") \
            from None
    _guarded(str(name_or_path), limits.check_nesting, doc, "the document")
    return parse_scenario(doc, str(name_or_path))


def canonical(obj: Any) -> str:
    """A stable JSON text of a spec, for comparing runs."""
    return json.dumps(obj, sort_keys=True, default=list)
