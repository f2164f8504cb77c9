"""Writing a planned path's poses to a file a robot stack reads: JSON, YAML or CSV.

Every format holds the poses (x, y, yaw) of :attr:`srah_ompl.api.PlanResult.poses` in the
map frame: x and y in map units (metres for a ROS map), yaw in radians.

* ``.json``: ``{"frame_id": "map", "poses": [{"x": ..., "y": ..., "yaw": ...}, ...]}``;
* ``.yaml`` / ``.yml``: the field names of a ROS ``nav_msgs/Path`` message (``header.frame_id``,
  ``poses[i].pose.position`` and ``poses[i].pose.orientation`` as a unit quaternion about
  z), so that it loads into that message as it is;
* ``.csv``: a header ``x,y,yaw`` and one pose per line.

A file is written next to its final name and then renamed, so an interrupted write never
leaves half a path behind.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path

import numpy as np
import yaml

__all__ = ["PATH_FORMATS", "write_poses", "poses_document", "nav_msgs_path"]

#: File types :func:`write_poses` writes, by extension.
PATH_FORMATS = ("json", "yaml", "yml", "csv")


def poses_document(poses: np.ndarray, frame_id: str = "map") -> dict:
    """``{"frame_id": ..., "poses": [{"x", "y", "yaw"}, ...]}`` of an (m, 3) array."""
    return {"frame_id": frame_id,
            "poses": [{"x": float(x), "y": float(y), "yaw": float(t)} for x, y, t in poses]}


def nav_msgs_path(poses: np.ndarray, frame_id: str = "map") -> dict:
    """The poses as the fields of a ``nav_msgs/Path`` message (yaw as a quaternion).

    >>> m = nav_msgs_path(np.array([[1.0, 2.0, math.pi]]))
    >>> m["header"]["frame_id"], m["poses"][0]["pose"]["orientation"]["w"] < 1e-12
    ('map', True)
    """
    out = []
    for x, y, yaw in poses:
        out.append({"header": {"frame_id": frame_id},
                    "pose": {"position": {"x": float(x), "y": float(y), "z": 0.0},
                             "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2.0),
                                             "w": math.cos(yaw / 2.0)}}})
    return {"header": {"frame_id": frame_id}, "poses": out}


def _text(poses: np.ndarray, kind: str, frame_id: str) -> str:
    if kind == "json":
        return json.dumps(poses_document(poses, frame_id)) + "\n"
    if kind in ("yaml", "yml"):
        return yaml.safe_dump(nav_msgs_path(poses, frame_id), sort_keys=False)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["x", "y", "yaw"])
    writer.writerows([repr(float(v)) for v in row] for row in poses)
    return buf.getvalue()


def write_poses(poses: np.ndarray, path: str | Path, frame_id: str = "map") -> Path:
    """Write (m, 3) ``poses`` to ``path`` in the format its extension names.

    Raises ValueError for an extension not in :data:`PATH_FORMATS`; OSError if the file
    cannot be written.
    """
    out = Path(path)
    kind = out.suffix.lower().lstrip(".")
    if kind not in PATH_FORMATS:
        raise ValueError(f"{path}: unknown path file type {out.suffix!r}; use one of "
                         + ", ".join("." + f for f in PATH_FORMATS))
    text = _text(np.asarray(poses, dtype=np.float64).reshape(-1, 3), kind, frame_id)
    tmp = out.with_name(f".{out.name}.part")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    return out
