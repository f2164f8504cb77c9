"""Map files: Moving AI .map/.scen, ROS map_server .yaml + PGM/PNG, and `srah scen`."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import grid
from srah_ompl.cli import main as srah
from srah_ompl.experiments.scen import run_scen
from srah_ompl.worlds.map_files import MapError, load_map
from srah_ompl.worlds.movingai import (
    cell_to_movingai,
    load_movingai_map,
    load_scen,
    movingai_to_cell,
)
from srah_ompl.worlds.map_image import read_image
from srah_ompl.worlds.ros_map import OccupancyMap, load_ros_map
from srah_ompl.worlds.map_world import map_world, random_endpoints
from srah_ompl.worlds.world import maze

SHARED = Path(__file__).resolve().parents[2] / "shared" / "data" / "maps"
MOVINGAI = SHARED / "movingai"
ROS = SHARED / "ros"
needs_shared = pytest.mark.skipif(not SHARED.is_dir(), reason="shared map data not available")

SCEN_FILES = ["random-32-32-10-random-1.scen", "room-32-32-4.scen", "arena.map.scen",
              "Berlin_1_256.scen"]


# ----------------------------------------------------------------- Moving AI, shared files


@needs_shared
@pytest.mark.parametrize("name", SCEN_FILES)
def test_every_shared_problem_reproduces_its_optimal_length(name):
    problems = load_scen(MOVINGAI / name)
    if name.startswith("Berlin"):
        assert len(problems) == 1010
        rng = np.random.default_rng(0)
        problems = [problems[i] for i in np.sort(rng.choice(len(problems), 200, replace=False))]
    blocked = load_movingai_map(MOVINGAI / Path(problems[0].map_name).name)
    assert blocked.shape == (problems[0].height, problems[0].width)
    for p in problems:
        plan = grid.astar(blocked, p.start, p.goal, connectivity=8)
        assert plan.found, p
        assert abs(plan.cost - p.optimal) <= p.tolerance, (p, plan.cost)
        assert p.tolerance <= 1e-3 + 1e-12


@needs_shared
def test_scen_coordinates_are_flipped_once():
    # First Berlin problem: start x 143, y 219 (from the top) -> row 255 - 219 = 36, col 143.
    p = load_scen(MOVINGAI / "Berlin_1_256.scen")[0]
    assert (p.bucket, p.map_name, p.width, p.height) == (26, "Berlin_1_256.map", 256, 256)
    assert p.start == (36, 143) and p.goal == (55, 46)
    assert p.optimal == pytest.approx(104.87005768)
    arena = load_scen(MOVINGAI / "arena.map.scen")
    assert arena[0].map_name == "maps/dao/arena.map" and arena[0].decimals == 0


@needs_shared
def test_berlin_crlf_map_matches_its_text():
    raw = (MOVINGAI / "Berlin_1_256.map").read_bytes()
    assert b"\r\n" in raw
    rows = raw.decode().split("\r\n")[4:4 + 256]
    blocked = load_movingai_map(MOVINGAI / "Berlin_1_256.map")
    for y, row in enumerate(rows):  # file row y is map row 255 - y
        assert blocked[255 - y].tolist() == [ch not in ".GS" for ch in row]


@needs_shared
def test_run_scen_berlin_all_problems():
    r = run_scen(MOVINGAI / "Berlin_1_256.scen")
    assert r["n"] == r["solved"] == r["within_tolerance"] == 1010
    assert r["max_abs_error"] < 1e-3 and r["median_ms"] > 0


@needs_shared
def test_run_scen_risk_planner_and_sample():
    r = run_scen(MOVINGAI / "room-32-32-4.scen", planner="srah", limit=40, seed=1)
    assert r["n"] == r["solved"] == 40
    assert r["max_abs_error"] is None and r["mean_ratio"] >= 1.0 - 1e-9
    assert r["risk_exposure"] <= r["astar_risk_exposure"]
    again = run_scen(MOVINGAI / "room-32-32-4.scen", planner="srah", limit=40, seed=1)
    assert again["mean_ratio"] == r["mean_ratio"]


@pytest.mark.parametrize("planner", ["astar", "srah"])
def test_run_scen_totals_are_those_of_its_rows(tmp_path, planner):
    from srah_ompl.worlds.world import random_world

    blocked = random_world(16, 0.25, 3).blocked
    _write_map(tmp_path / "m.map", blocked)
    free = np.argwhere(~blocked)
    rng = np.random.default_rng(0)
    lines = ["version 1"]
    for _ in range(25):
        (r0, c0), (r1, c1) = free[rng.choice(len(free), 2, replace=False)]
        best = grid.astar(blocked, (int(r0), int(c0)), (int(r1), int(c1)), connectivity=8)
        if best.found:
            (x0, y0), (x1, y1) = cell_to_movingai((r0, c0), 16), cell_to_movingai((r1, c1), 16)
            lines.append(f"0\tm.map\t16\t16\t{x0}\t{y0}\t{x1}\t{y1}\t{best.cost:.8f}")
    (tmp_path / "m.scen").write_text("\n".join(lines) + "\n")
    r = run_scen(tmp_path / "m.scen", planner=planner)
    rows = r["problems"]
    solved = [row for row in rows if row["solved"]]
    assert r["n"] == len(rows) == len(lines) - 1 and r["solved"] == len(solved)
    assert r["within_tolerance"] == sum(row["within_tolerance"] for row in rows)
    times = sorted(row["ms"] for row in rows)
    assert r["p95_ms"] == times[math.ceil(0.95 * len(times)) - 1]  # nearest rank, by hand
    if planner == "astar":
        assert r["max_abs_error"] == max(abs(row["cost"] - row["optimal"]) for row in solved)
        assert r["within_tolerance"] == len(solved) and r["mean_ratio"] is None
    else:
        ratios = [row["length"] / row["optimal"] for row in solved if row["optimal"] > 0]
        assert r["mean_ratio"] == pytest.approx(np.mean(ratios), rel=1e-12)
        risk = sum(row["risk_exposure"] for row in solved)
        ref = sum(row["astar_risk_exposure"] for row in solved)
        assert r["risk_reduction"] == pytest.approx(1 - risk / ref, rel=1e-12)
        assert r["max_abs_error"] is None


@needs_shared
def test_scen_command_json(capsys):
    assert srah(["scen", str(MOVINGAI / "arena.map.scen"), "--planner", "dstar-lite",
                         "--limit", "20", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc) == {"n", "solved", "max_abs_error", "mean_ratio", "median_ms", "p95_ms"}
    assert doc["n"] == doc["solved"] == 20 and doc["max_abs_error"] < 1e-3


def test_scen_command_errors_exit_2(tmp_path, capsys):
    assert srah(["scen", str(tmp_path / "none.scen")]) == 2
    assert "none.scen: cannot read" in capsys.readouterr().err
    (tmp_path / "a.scen").write_text("version 1\n0\tmissing.map\t3\t3\t0\t0\t1\t1\t1.41421356\n")
    assert srah(["scen", str(tmp_path / "a.scen")]) == 2
    assert "missing.map: cannot read" in capsys.readouterr().err
    assert srah(["scen", str(tmp_path / "a.scen"), "--planner", "nope"]) == 2
    assert "unknown planner" in capsys.readouterr().err


# ----------------------------------------------------------------- Moving AI, synthetic


def _write_map(path: Path, blocked: np.ndarray, newline="\n") -> None:
    h, w = blocked.shape
    rows = ["".join("@" if b else "." for b in blocked[h - 1 - y]) for y in range(h)]
    path.write_bytes(newline.join(["type octile", f"height {h}", f"width {w}", "map", *rows, ""]).encode())


def test_four_connected_on_a_map_with_only_orthogonal_moves(tmp_path):
    import networkx as nx

    blocked = maze(8, seed=4)
    h, w = blocked.shape
    _write_map(tmp_path / "maze.map", blocked, newline="\r\n")
    assert np.array_equal(load_movingai_map(tmp_path / "maze.map"), blocked)
    g = nx.grid_2d_graph(h, w)
    g.remove_nodes_from([tuple(c) for c in np.argwhere(blocked)])
    free = np.argwhere(~blocked)
    rng = np.random.default_rng(1)
    lines = ["version 1"]
    for k in range(30):
        s, t = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2))
        d = nx.shortest_path_length(g, s, t)
        (sx, sy), (gx, gy) = cell_to_movingai(s, h), cell_to_movingai(t, h)
        lines.append(f"{k % 4}\tmaze.map\t{w}\t{h}\t{sx}\t{sy}\t{gx}\t{gy}\t{d}")
    (tmp_path / "maze.scen").write_text("\n".join(lines) + "\n")
    for connectivity in (4, 8):
        r = run_scen(tmp_path / "maze.scen", connectivity=connectivity)
        assert r["n"] == r["solved"] == r["within_tolerance"] == 30
        # The file's optima are 8-connected: no error against them is claimed for 4 moves.
        assert r["max_abs_error"] == (0.0 if connectivity == 8 else None)
        assert r["optima_comparable"] == (connectivity == 8)


def test_terrain_characters_and_swamp(tmp_path):
    f = tmp_path / "t.map"
    f.write_text("type octile\nheight 2\nwidth 7\nmap\n.GS@OTW\n.......\n")
    assert load_movingai_map(f)[1].tolist() == [False, False, False, True, True, True, True]
    assert load_map(f).shape == (2, 7)


def test_start_equals_goal_problem(tmp_path):
    _write_map(tmp_path / "m.map", np.zeros((3, 3), bool))
    (tmp_path / "m.scen").write_text("version 1\n0\tm.map\t3\t3\t1\t1\t1\t1\t0\n")
    [p] = load_scen(tmp_path / "m.scen")
    assert p.start == p.goal == (1, 1) and p.optimal == 0.0
    r = run_scen(tmp_path / "m.scen")
    assert r["solved"] == 1 and r["max_abs_error"] == 0.0


def test_movingai_conversion_round_trip():
    for x, y in [(0, 0), (5, 2), (9, 9)]:
        assert cell_to_movingai(movingai_to_cell(x, y, 10), 10) == (x, y)


HEADER = "type octile\nheight 2\nwidth 3\nmap\n"


@pytest.mark.parametrize("text, message", [
    ("", r"t.map:1: expected 'type <value>', got the end of the file"),
    ("type octile\nheight 2\n", r"t.map:3: expected 'width <value>'"),
    ("type octile\nwidth 3\nheight 2\nmap\n...\n...\n", r"t.map:2: expected 'height <value>'"),
    ("type hex\nheight 2\nwidth 3\nmap\n...\n...\n", r"t.map:1: map type must be 'octile'"),
    ("type octile\nheight x\nwidth 3\nmap\n", r"t.map:2: height must be a positive integer"),
    ("type octile\nheight 2\nwidth 0\nmap\n", r"t.map:3: width must be a positive integer"),
    ("type octile\nheight 2\nwidth 3\nmop\n", r"t.map:4: expected 'map'"),
    (HEADER + "...\n", r"t.map:6: 2 map rows announced, 1 found \(truncated file\?\)"),
    (HEADER + "...\n..\n", r"t.map:6: row has 2 characters, width is 3"),
    (HEADER + "...\n.x.\n", r"t.map:6: unknown terrain character 'x' at column 1"),
    (HEADER + "...\n. .\n", r"t.map:6: unknown terrain character ' '"),
    (HEADER + "...\n...\n...\n", r"t.map:7: text after the 2 map rows"),
])
def test_malformed_map_files(tmp_path, text, message):
    f = tmp_path / "t.map"
    f.write_text(text)
    with pytest.raises(MapError, match=message):
        load_movingai_map(f)


def test_map_binary_and_missing_files(tmp_path):
    f = tmp_path / "t.map"
    f.write_bytes(HEADER.encode() + b"..\xff\n...\n")
    with pytest.raises(MapError, match=r"t.map:5: not an ASCII text file"):
        load_movingai_map(f)
    with pytest.raises(MapError, match=r"nowhere.map: cannot read"):
        load_map(tmp_path / "nowhere.map")
    with pytest.raises(MapError, match=r"x.txt: unknown map format"):
        load_map(tmp_path / "x.txt")


SCEN_LINE = "0\tm.map\t3\t3\t0\t0\t2\t2\t2.82842712\n"


@pytest.mark.parametrize("text, message", [
    ("", r"s.scen:1: expected 'version 1', got an empty file"),
    ("version 2\n" + SCEN_LINE, r"s.scen:1: unsupported .scen version '2'"),
    ("versio 1\n", r"s.scen:1: expected 'version 1'"),
    ("version 1\n" + SCEN_LINE + "0\tm.map\t3\t3\t0\t0\n", r"s.scen:3: expected 9 fields .* got 6 \(truncated line\?\)"),
    ("version 1\n0\tm.map\t3\t3\ta\t0\t2\t2\t2.8\n", r"s.scen:2: start x must be an integer, got 'a'"),
    ("version 1\n0\tm.map\t3\t3\t0\t0\t2\t2\tlong\n", r"s.scen:2: optimal length must be a number"),
    ("version 1\n0\tm.map\t3\t3\t0\t0\t2\t2\t-1\n", r"s.scen:2: optimal length must be finite and >= 0"),
    ("version 1\n0\tm.map\t3\t3\t0\t0\t3\t2\t2.8\n", r"s.scen:2: goal \(3, 2\) lies outside the 3 x 3 map"),
])
def test_malformed_scen_files(tmp_path, text, message):
    f = tmp_path / "s.scen"
    f.write_text(text)
    with pytest.raises(MapError, match=message):
        load_scen(f)


def test_scen_map_size_and_blocked_endpoint_are_errors(tmp_path):
    _write_map(tmp_path / "m.map", np.zeros((2, 3), bool))
    (tmp_path / "s.scen").write_text("version 1\n" + SCEN_LINE)
    with pytest.raises(MapError, match=r"s.scen:2: the problem is for a 3 x 3 map"):
        run_scen(tmp_path / "s.scen")
    b = np.zeros((3, 3), bool)
    b[0, 2] = True  # Moving AI (2, 2) is row 0, col 2
    _write_map(tmp_path / "m.map", b)
    with pytest.raises(MapError, match=r"s.scen:2: goal cell \(0, 2\) is blocked"):
        run_scen(tmp_path / "s.scen")


# ----------------------------------------------------------------- ROS map_server

# The nav2 map_server test map (testmap.png), read by eye from the image: '#' black, '.' white,
# image row 0 (the top) first.
NAV2_TESTMAP = [
    "#.........",
    "#.....##..",
    "#.....##..",
    "#.....##..",
    "#.....##..",
    "#.........",
    "#.........",
    "####..###.",
    "####..###.",
    "..........",
]


@needs_shared
def test_nav2_testmap_cell_by_cell():
    m = load_ros_map(ROS / "nav2_testmap" / "testmap.yaml")
    assert m.image.name == "testmap.png" and m.mode == "trinary" and not m.negate
    assert m.resolution == 0.1 and m.origin == (2.0, 3.0, 1.0)
    assert (m.occupied_thresh, m.free_thresh) == (0.65, 0.196)
    expected = np.array([[ch == "#" for ch in row] for row in NAV2_TESTMAP])[::-1]
    assert m.blocked.shape == (10, 10)
    for r in range(10):
        for c in range(10):
            assert m.blocked[r, c] == expected[r, c], (r, c)
    assert set(np.unique(m.occupancy)) == {0, 100}
    # The bottom-left cell (image bottom row, free) and the top-left one (black).
    assert not m.blocked[0, 0] and m.blocked[9, 0]
    # origin yaw 1 rad: the centre of cell (0, 0) lies at origin + R(1) (0.05, 0.05)
    x, y = m.cell_to_world(0, 0)
    assert x == pytest.approx(2.0 + 0.05 * (math.cos(1) - math.sin(1)))
    assert y == pytest.approx(3.0 + 0.05 * (math.sin(1) + math.cos(1)))
    assert load_map(ROS / "nav2_testmap" / "testmap.yaml").blocked.tolist() == m.blocked.tolist()


@needs_shared
def test_turtlebot3_map_unknown_cells():
    path = ROS / "turtlebot3_world" / "map.yaml"
    m = load_ros_map(path)
    pixels = read_image(ROS / "turtlebot3_world" / "map.pgm")
    assert pixels.shape == (384, 384, 1) and m.shape == (384, 384)
    unknown = m.occupancy == -1
    assert np.array_equal(unknown, (pixels[:, :, 0] == 205 / 255)[::-1])  # map_saver's grey
    assert np.array_equal(m.blocked, (m.occupancy == 100) | unknown)
    free_map = load_ros_map(path, unknown_free=True)
    assert np.array_equal(free_map.blocked, m.occupancy == 100)
    x, y = m.cell_to_world(0, 0)
    assert (x, y) == pytest.approx((-10.0 + 0.025, -10.0 + 0.025))


@given(st.integers(0, 49), st.integers(0, 29), st.floats(-3.2, 3.2), st.floats(0.01, 2.0),
       st.floats(-50, 50), st.floats(-50, 50))
def test_cell_world_round_trip(row, col, yaw, res, ox, oy):
    m = OccupancyMap(np.zeros((50, 30), bool), np.zeros((50, 30), np.int8), res, (ox, oy, yaw),
                     "trinary", False, 0.65, 0.196, Path("x.pgm"))
    x, y = m.cell_to_world(row, col)
    assert m.world_to_cell(x, y) == (row, col)
    # Every point of the cell maps back to it, not only the centre.
    c, s = math.cos(yaw), math.sin(yaw)
    for u, v in ((0.01, 0.01), (0.99, 0.5), (0.5, 0.99)):
        px = ox + c * (col + u) * res - s * (row + v) * res
        py = oy + s * (col + u) * res + c * (row + v) * res
        assert m.world_to_cell(px, py) == (row, col)


def test_world_conversion_arrays():
    m = OccupancyMap(np.zeros((4, 5), bool), np.zeros((4, 5), np.int8), 0.5, (1.0, -2.0, 0.0),
                     "trinary", False, 0.65, 0.196, Path("x.pgm"))
    rows, cols = np.array([0, 3]), np.array([4, 0])
    x, y = m.cell_to_world(rows, cols)
    assert x.tolist() == [3.25, 1.25] and y.tolist() == [-1.75, -0.25]
    r, c = m.world_to_cell(x, y)
    assert r.tolist() == [0, 3] and c.tolist() == [4, 0]
    assert m.world_to_cell(0.9, -2.1) == (-1, -1) and not m.contains(-1, -1)


def _pgm_p5(path: Path, pixels: np.ndarray, maxval: int = 255, comment: bool = True) -> None:
    h, w = pixels.shape
    head = b"P5\n" + (b"# a comment\n" if comment else b"") + f"{w} {h}\n{maxval}\n".encode()
    body = pixels.astype(">u2" if maxval > 255 else np.uint8).tobytes()
    path.write_bytes(head + body)


def _pgm_p2(path: Path, pixels: np.ndarray, maxval: int = 255) -> None:
    h, w = pixels.shape
    rows = "\n".join(" ".join(str(int(v)) for v in row) for row in pixels)
    path.write_text(f"P2\n# ascii\n{w} {h}\n{maxval}\n{rows}\n")


def _yaml(path: Path, img: str, **keys) -> Path:
    doc = {"image": img, "resolution": 0.05, "origin": "[0.0, 0.0, 0.0]", "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    doc.update(keys)
    path.write_text("".join(f"{k}: {v}\n" for k, v in doc.items() if v is not None))
    return path


ROW = np.array([[0, 50, 100, 128, 200, 254, 255]])


def test_thresholds_and_negate_as_map_server_documents(tmp_path):
    _pgm_p5(tmp_path / "a.pgm", ROW)
    # p = (255 - v) / 255: 1.0, .80, .61, .50, .22, .004, 0
    m = load_ros_map(_yaml(tmp_path / "a.yaml", "a.pgm"))
    assert m.occupancy[0].tolist() == [100, 100, -1, -1, -1, 0, 0]
    assert m.blocked[0].tolist() == [True, True, True, True, True, False, False]
    free = load_ros_map(tmp_path / "a.yaml", unknown_free=True)
    assert free.blocked[0].tolist() == [True, True, False, False, False, False, False]
    # negate: p = v / 255: 0, .196 (just above .196), .39, .50, .78, .996, 1
    m = load_ros_map(_yaml(tmp_path / "n.yaml", "a.pgm", negate=1))
    assert m.occupancy[0].tolist() == [0, -1, -1, -1, 100, 100, 100]
    # thresholds compare strictly: p = 1 is not > occupied_thresh = 1, p = 0 not < 0.
    m = load_ros_map(_yaml(tmp_path / "s.yaml", "a.pgm", occupied_thresh=1.0, free_thresh=0.0))
    assert m.occupancy[0].tolist() == [-1] * 7
    # the image's top row is the map's top row
    _pgm_p5(tmp_path / "b.pgm", np.array([[0, 0], [255, 255]]))
    m = load_ros_map(_yaml(tmp_path / "b.yaml", "b.pgm"))
    assert m.blocked.tolist() == [[False, False], [True, True]]


def test_p2_and_16_bit_pgm_agree_with_p5(tmp_path):
    _pgm_p5(tmp_path / "a.pgm", ROW, comment=False)
    _pgm_p2(tmp_path / "b.pgm", ROW)
    _pgm_p5(tmp_path / "c.pgm", ROW * 257, maxval=65535)
    ref = load_ros_map(_yaml(tmp_path / "a.yaml", "a.pgm")).occupancy
    for name in ("b", "c"):
        m = load_ros_map(_yaml(tmp_path / f"{name}.yaml", f"{name}.pgm"))
        assert np.array_equal(m.occupancy, ref)
    assert read_image(tmp_path / "c.pgm")[:, :, 0].tolist() == (ROW * 257 / 65535).tolist()


def test_scale_and_raw_modes(tmp_path):
    _pgm_p5(tmp_path / "a.pgm", ROW)
    m = load_ros_map(_yaml(tmp_path / "a.yaml", "a.pgm", mode="scale"))
    p = (255 - ROW[0]) / 255
    between = [int(np.rint((q - 0.196) / (0.65 - 0.196) * 100)) for q in p[2:5]]
    assert m.occupancy[0].tolist() == [100, 100, *between, 0, 0]
    assert m.blocked[0].tolist() == [True, True, False, False, False, False, False]
    _pgm_p5(tmp_path / "r.pgm", np.array([[0, 37, 100, 101, 255]]))
    m = load_ros_map(_yaml(tmp_path / "r.yaml", "r.pgm", mode="raw"))
    assert m.occupancy[0].tolist() == [0, 37, 100, -1, -1]
    assert m.blocked[0].tolist() == [False, False, True, True, True]


def test_png_image(tmp_path):
    import matplotlib.image

    grey = np.array([[0, 255, 128], [255, 255, 0]], dtype=np.uint8)
    matplotlib.image.imsave(tmp_path / "m.png", grey, cmap="gray", vmin=0, vmax=255)
    m = load_ros_map(_yaml(tmp_path / "m.yaml", "m.png"))
    # rows flipped: the image's bottom row is row 0
    assert m.occupancy.tolist() == [[0, 0, 100], [100, 0, -1]]


@pytest.mark.parametrize("keys, message", [
    ({"image": None}, r"m.yaml: missing key 'image'"),
    ({"negate": None}, r"m.yaml: missing key 'negate'"),
    ({"resolution": "fast"}, r"m.yaml:2: key 'resolution' must be a number"),
    ({"resolution": 0}, r"m.yaml:2: key 'resolution' must be > 0"),
    ({"origin": "[1.0, 2.0]"}, r"m.yaml:3: key 'origin' must be three numbers"),
    ({"origin": "[1.0, 2.0"},
     r"m.yaml:4: not valid YAML: expected ',' or ']', .* \(while parsing a flow sequence on line 3\)"),
    ({"origin": "[1.0, .nan, 0]"}, r"m.yaml:3: key 'origin' must be three finite numbers"),
    ({"origin": "[x, 0, 0]"}, r"m.yaml:3: key 'origin' must be three numbers"),
    ({"resolution": ".inf"}, r"m.yaml:2: key 'resolution' must be a finite number"),
    ({"resolution": ".nan"}, r"m.yaml:2: key 'resolution' must be a finite number"),
    ({"resolution": "true"}, r"m.yaml:2: key 'resolution' must be a number"),
    ({"occupied_thresh": "-.inf"}, r"m.yaml:5: key 'occupied_thresh' must be a finite number"),
    ({"free_thresh": ".NaN"}, r"m.yaml:6: key 'free_thresh' must be a finite number"),
    ({"image": "[a.pgm]"}, r"m.yaml:1: key 'image' must be the image file name"),
    ({"negate": 2}, r"m.yaml:4: key 'negate' must be 0 or 1"),
    ({"occupied_thresh": 1.5}, r"m.yaml:5: key 'occupied_thresh' must lie in \[0, 1\]"),
    ({"free_thresh": 0.7}, r"m.yaml:6: key 'free_thresh' \(0.7\) must be below"),
    ({"mode": "fancy"}, r"m.yaml:7: key 'mode' must be one of trinary, scale, raw"),
    ({"image": "gone.pgm"}, r"m.yaml:1: key 'image': image file .*gone.pgm.* not found"),
])
def test_malformed_yaml(tmp_path, keys, message):
    _pgm_p5(tmp_path / "a.pgm", ROW)
    with pytest.raises(MapError, match=message):
        load_ros_map(_yaml(tmp_path / "m.yaml", "a.pgm", **keys))


def test_yaml_syntax_errors(tmp_path):
    _pgm_p5(tmp_path / "a.pgm", ROW)
    good = _yaml(tmp_path / "g.yaml", "a.pgm").read_text()
    for text, message in [
        (good + "resolution: 0.1\n", r"b.yaml:7: key 'resolution' appears twice \(first on line 2\)"),
        (good + "just words\n",
         r"b.yaml:8: not valid YAML: could not find expected ':' \(while scanning a simple key on line 7\)"),
        (good + "  nested: 1\n", r"b.yaml:7: not valid YAML: mapping values are not allowed here"),
        (good + "extra: [1, 2\n", r"b.yaml:8: not valid YAML: expected ',' or ']'"),
        (good + "---\nimage: a.pgm\n", r"b.yaml:7: not valid YAML: expected a single document in the stream on line 1, but found another document"),
        ("", r"b.yaml: the file is empty"),
        ("# only a comment\n", r"b.yaml: the file is empty"),
        ("- image\n- a.pgm\n", r"b.yaml:1: expected 'key: value' lines, got a list"),
        ("a.pgm\n", r"b.yaml:1: expected 'key: value' lines, got a single value"),
    ]:
        (tmp_path / "b.yaml").write_text(text)
        with pytest.raises(MapError, match=message):
            load_ros_map(tmp_path / "b.yaml")
    (tmp_path / "b.yaml").write_bytes(b"image: \xff\n")
    with pytest.raises(MapError, match=r"b.yaml: cannot read"):
        load_ros_map(tmp_path / "b.yaml")
    # comments, quotes, booleans, blank lines, unknown keys (of any YAML form) are fine,
    # and so are YAML 1.2 numbers such as 5e-2, which YAML 1.1 would read as strings
    (tmp_path / "c.yaml").write_text(
        "# a map\nimage: 'a.pgm'  # the image\n\nresolution: 5e-2\norigin: [ 0, 0, 0 ]\n"
        "negate: false\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\nextra: x\n")
    assert load_ros_map(tmp_path / "c.yaml").resolution == 0.05
    (tmp_path / "d.yaml").write_text(
        "---\nimage: \"a.pgm\"\nresolution: 1.0e-1\norigin: [-1e1, +2.5, 0.0]\nnegate: 1\n"
        "occupied_thresh: 6.5e-1\nfree_thresh: .196\nmode: Scale\nextra: {a: 1}\n"
        "nested:\n  b: [1, 2]\n...\n")
    m = load_ros_map(tmp_path / "d.yaml")
    assert (m.resolution, m.origin, m.negate, m.mode) == (0.1, (-10.0, 2.5, 0.0), True, "scale")
    assert (m.occupied_thresh, m.free_thresh) == (0.65, 0.196)


@pytest.mark.parametrize("data, message", [
    (b"P6\n1 1\n255\n\x00", r"a.pgm: not a PGM image"),
    (b"P5\n2 2\n255\n\x00\x00\x00", r"a.pgm: PGM data truncated: 4 pixels"),
    (b"P5\n2", r"a.pgm: truncated PGM header"),
    (b"P5\n2 x\n255\n", r"a.pgm: bad PGM header field"),
    (b"P5\n1 1\n0\n\x00", r"a.pgm: PGM maxval must be in \[1, 65535\]"),
    (b"P2\n2 1\n255\n1\n", r"a.pgm: PGM data truncated: 2 pixels announced, 1 found"),
    (b"P2\n2 1\n100\n1 200\n", r"a.pgm: PGM pixel value 200 exceeds maxval 100"),
])
def test_malformed_pgm(tmp_path, data, message):
    (tmp_path / "a.pgm").write_bytes(data)
    with pytest.raises(MapError, match=message):
        load_ros_map(_yaml(tmp_path / "m.yaml", "a.pgm"))


def test_unreadable_png_is_a_map_error(tmp_path):
    (tmp_path / "a.png").write_bytes(b"not a png")
    with pytest.raises(MapError, match=r"a.png: cannot read the image"):
        load_ros_map(_yaml(tmp_path / "m.yaml", "a.png"))


# ----------------------------------------------------------------- worlds on maps


@given(st.integers(0, 10_000))
def test_random_endpoints_are_free_distinct_and_connected(seed):
    blocked = maze(4, seed=2)
    blocked[1, 1:4] = True  # cut a piece off, so some cells are disconnected
    s, g = random_endpoints(blocked, seed)
    assert s != g and not blocked[s] and not blocked[g]
    assert grid.bfs(blocked, s, g).found
    assert random_endpoints(blocked, seed) == (s, g)


@needs_shared
def test_map_world_from_file_is_cached_and_seeded():
    w1 = map_world(MOVINGAI / "Berlin_1_256.map", seed=7)
    w2 = map_world(str(MOVINGAI / "Berlin_1_256.map"), seed=7)
    assert (w1.start_cell, w1.goal_cell) == (w2.start_cell, w2.goal_cell)
    assert grid.astar(w1.blocked, w1.start_cell, w1.goal_cell, connectivity=8).found
    w1.blocked[w1.start_cell] = True  # the world's copy is its own
    assert not map_world(MOVINGAI / "Berlin_1_256.map", seed=7).blocked[w2.start_cell]


def test_pillow_reads_with_the_map_pixel_bound(tmp_path):
    from PIL import Image

    from srah_ompl.base.limits import MAX_MAP_PIXELS

    _pgm_p5(tmp_path / "a.pgm", ROW)
    read_image(tmp_path / "a.pgm")
    assert Image.MAX_IMAGE_PIXELS == MAX_MAP_PIXELS


@pytest.mark.parametrize("mode", ["L", "I;16", "P", "RGB", "1"])
def test_png_modes_read_as_the_pgm_does(tmp_path, mode):
    from PIL import Image

    grey = (ROW > 127).astype(np.uint8) * 255 if mode == "1" else ROW.astype(np.uint8)
    _pgm_p5(tmp_path / "a.pgm", grey)
    img = Image.fromarray(grey, "L")
    img = img.convert(mode) if mode != "I;16" else Image.fromarray(grey.astype(np.uint16) * 257)
    img.save(tmp_path / "m.png")
    got = load_ros_map(_yaml(tmp_path / "m.yaml", "m.png")).occupancy
    assert np.array_equal(got, load_ros_map(_yaml(tmp_path / "a.yaml", "a.pgm")).occupancy)


def test_pgm_of_another_maxval_is_rescaled_to_8_bits(tmp_path):
    (tmp_path / "a.pgm").write_bytes(b"P5\n3 1\n4\n\x00\x02\x04")
    (tmp_path / "b.pgm").write_bytes(b"P2\n3 1\n4\n0 2 4\n")
    for name in ("a", "b"):  # 2 / 4 -> round(127.5) = 128 of 255
        assert read_image(tmp_path / f"{name}.pgm")[0, :, 0].tolist() == [0.0, 128 / 255, 1.0]
