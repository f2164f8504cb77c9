"""`srah plan` with poses: --start X,Y,YAW, --simplify, --spacing, --path-out in three formats."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest
import yaml

from srah_ompl.path_files import nav_msgs_path, poses_document, write_poses


def srah(*args):
    return subprocess.run([sys.executable, "-m", "srah_ompl", *args], capture_output=True,
                          text=True, timeout=120)


BASE = ("plan", "--random", "15,0.2,7", "--start", "0.5,0.5,1.0", "--goal", "14.5,14.5,-0.5")


def test_json_poses_beside_the_old_fields_and_every_file_format(tmp_path):
    out = {ext: tmp_path / f"p.{ext}" for ext in ("json", "yaml", "csv")}
    docs = {}
    for ext, f in out.items():
        r = srah(*BASE, "--planner", "astar-risk", "--connectivity", "8", "--simplify",
                 "--spacing", "0.5", "--json", "--path-out", str(f))
        assert r.returncode == 0, r.stderr
        docs[ext] = json.loads(r.stdout)
    doc = docs["json"]
    poses = np.array([[p["x"], p["y"], p["yaw"]] for p in doc["poses"]])
    assert doc["frame_id"] == "map" and poses[0].tolist() == [0.5, 0.5, 1.0]
    assert poses[-1].tolist() == [14.5, 14.5, -0.5]
    assert (np.hypot(*np.diff(poses[:, :2], axis=0).T) <= 0.5 + 1e-9).all()
    assert json.loads(out["json"].read_text()) == {"frame_id": "map", "poses": doc["poses"]}
    msg = yaml.safe_load(out["yaml"].read_text())
    assert msg["header"]["frame_id"] == "map" and len(msg["poses"]) == len(poses)
    q = msg["poses"][0]["pose"]["orientation"]
    assert 2 * math.atan2(q["z"], q["w"]) == pytest.approx(1.0)
    assert msg["poses"][-1]["pose"]["position"]["x"] == 14.5
    rows = list(csv.DictReader(out["csv"].open()))
    assert [float(rows[-1][k]) for k in ("x", "y", "yaw")] == [14.5, 14.5, -0.5]
    assert len(rows) == len(poses)


def test_risk_option_changes_what_a_grid_planner_minimises():
    a = json.loads(srah(*BASE, "--planner", "astar", "--json").stdout)
    b = json.loads(srah(*BASE, "--planner", "astar", "--risk", "phi", "--json").stdout)
    assert a["objective"] == "length" and b["objective"] == "risk"


@pytest.mark.parametrize("extra, message", [
    (("--spacing", "0"), "--spacing must be a finite number > 0"),
    (("--path-out", "p.txt"), "--path-out p.txt: unknown file type '.txt'"),
    (("--goal-yaw-tolerance", "-1"), "--goal-yaw-tolerance must be an angle"),
    (("--risk", "bogus"), "risk must be one of"),
    (("--turning-radius", "-1"), "--turning-radius must be a finite number > 0"),
])
def test_bad_pose_options_exit_2_with_one_line(extra, message):
    r = srah(*BASE, *extra)
    assert r.returncode == 2 and message in r.stderr and "Traceback" not in r.stderr


def test_start_pose_must_be_numbers():
    r = srah("plan", "--random", "15,0.2,7", "--start", "0.5,0.5,x", "--goal", "1.5,1.5")
    assert r.returncode == 2 and "--start must be X,Y or X,Y,YAW" in r.stderr


def test_path_files_are_written_whole(tmp_path):
    poses = np.array([[0.0, 1.0, 0.5], [2.0, 3.0, -0.5]])
    f = write_poses(poses, tmp_path / "a.yml")
    assert yaml.safe_load(f.read_text()) == nav_msgs_path(poses)
    assert json.loads(write_poses(poses, tmp_path / "a.json").read_text()) == poses_document(poses)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "a.yml"]
    with pytest.raises(ValueError, match="unknown path file type"):
        write_poses(poses, tmp_path / "a.txt")


def test_a_car_like_motion_without_a_planner_plans_with_rrtstar():
    from srah_ompl.base.poses import curvatures

    r = srah("plan", "--random", "20,0.0,1", "--start", "2.5,2.5,0", "--goal", "15.5,15.5,1.57",
             "--motion", "reeds-shepp", "--turning-radius", "2", "--budget", "300",
             "--spacing", "0.1", "--json")
    assert r.returncode == 0 and r.stderr == "", r.stderr
    doc = json.loads(r.stdout)
    poses = np.array([[p["x"], p["y"], p["yaw"]] for p in doc["poses"]])
    assert poses[0].tolist() == [2.5, 2.5, 0.0] and poses[-1].tolist() == [15.5, 15.5, 1.57]
    assert curvatures(poses).max() <= 0.5 * (1 + 1e-6)
    r = srah("plan", "--random", "20,0.0,1", "--start", "2.5,2.5", "--goal", "15.5,15.5",
             "--planner", "srah", "--motion", "dubins")
    assert r.returncode == 2 and "unknown key 'motion' for planner 'srah'" in r.stderr


def test_srah_plan_simplifies_a_hybrid_astar_path_along_its_curves():
    from srah_ompl.base.poses import curvatures

    args = ("plan", "--random", "20,0.05,1", "--start", "2.5,2.5,0", "--goal", "15.5,15.5,1.57",
            "--planner", "hybrid-astar", "--motion", "reeds-shepp", "--turning-radius", "2",
            "--spacing", "0.1", "--json")
    raw, simple = srah(*args), srah(*args, "--simplify")
    assert raw.returncode == simple.returncode == 0, raw.stderr + simple.stderr
    a, b = json.loads(raw.stdout), json.loads(simple.stdout)
    assert b["cost"] <= a["cost"] + 1e-9
    poses = np.array([[p["x"], p["y"], p["yaw"]] for p in b["poses"]])
    assert poses[0].tolist() == [2.5, 2.5, 0.0]
    assert curvatures(poses).max() <= 0.5 * (1 + 1e-6)
    assert np.hypot(*np.diff(poses[:, :2], axis=0).T).max() <= 0.1 + 1e-9
