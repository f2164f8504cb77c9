"""The ROS 2 node ``srah_planner``: maps from ``/map``, plans served at ``~/get_plan``.

- subscribes to ``/map`` (``nav_msgs/OccupancyGrid``; reliable, transient local, depth 1,
  as map_server publishes it); each map replaces the one before
  (:func:`srah_ompl.ros.convert.grid_map_of`);
- serves ``nav_msgs/srv/GetPlan`` at ``/srah_planner/get_plan``: start and goal poses in
  the map's frame (metres), ``tolerance`` the goal radius in metres (0: the goal's cell).
  It plans with :func:`srah_ompl.api.plan` and answers a stamped ``nav_msgs/Path`` in the
  map's frame, poses at most ``spacing`` apart, each headed along the path and the last
  one at the goal's heading. A bad request (wrong frame, a NaN, off the map, in collision,
  no map yet) or no path gives an empty path and a warning naming the reason; the node
  never stops on a request;
- publishes each plan on ``/plan`` (for RViz);
- declares :data:`srah_ompl.ros.settings.SETTINGS` as parameters with descriptors; a
  change at run time is checked (:func:`srah_ompl.ros.settings.check`) and applied, or
  refused with the reason.

ROS (``rclpy`` and the message packages) is imported only when a node is built, so this
module imports without the ``ros`` extra.
"""

from __future__ import annotations

import math
import sys
import time
from types import SimpleNamespace
from typing import Any

import numpy as np

from srah_ompl.api import plan
from srah_ompl.ros.convert import grid_map_of, quaternion_of, yaw_of
from srah_ompl.ros.settings import SETTINGS, check, plan_arguments

__all__ = ["NODE_NAME", "RosUnavailable", "BadRequest", "import_ros", "PlannerNode", "main"]

NODE_NAME = "srah_planner"


class RosUnavailable(RuntimeError):
    """The ROS 2 wheels are not installed (or do not load)."""


class BadRequest(ValueError):
    """A request the node answers with an empty path; the message says why."""


def import_ros() -> SimpleNamespace:
    """The ROS modules the node uses; :class:`RosUnavailable` with a one-line reason."""
    try:
        import rclpy
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import OccupancyGrid, Path
        from nav_msgs.srv import GetPlan
        from rcl_interfaces.msg import (
            FloatingPointRange,
            IntegerRange,
            ParameterDescriptor,
            ParameterType,
            SetParametersResult,
        )
        from rclpy.exceptions import InvalidParameterTypeException
        from rclpy.executors import ExternalShutdownException
        from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    except ImportError as exc:  # also a wheel whose shared libraries do not load
        raise RosUnavailable(
            "srah ros-node needs the ROS 2 wheels: pip install 'srah-ompl[ros]' "
            f"(import failed: {exc})") from None
    return SimpleNamespace(**locals())


def _descriptor(ros: SimpleNamespace, s) -> Any:
    kind = f"PARAMETER_{s.ros_type.upper()}"
    d = ros.ParameterDescriptor(name=s.name, type=getattr(ros.ParameterType, kind),
                                description=s.description,
                                additional_constraints=s.constraints())
    if isinstance(s.default, float) and s.low is not None:
        d.floating_point_range = [ros.FloatingPointRange(from_value=float(s.low),
                                                         to_value=float(s.high), step=0.0)]
    elif isinstance(s.default, int) and not isinstance(s.default, bool) and s.low is not None:
        d.integer_range = [ros.IntegerRange(from_value=int(s.low), to_value=int(s.high),
                                            step=int(s.step))]
    return d


class PlannerNode:
    """The node and its state: the current map, its frame id and the settings.

    ``PlannerNode(ros)`` builds the node in the default context (after ``rclpy.init``);
    ValueError with a one-line reason when a parameter given at start-up is invalid.
    """

    def __init__(self, ros: SimpleNamespace, **node_options: Any) -> None:
        self.ros = ros
        self.node = ros.rclpy.create_node(NODE_NAME, **node_options)
        self.log = self.node.get_logger()
        for s in SETTINGS:
            try:
                self.node.declare_parameter(s.name, s.default, _descriptor(ros, s))
            except Exception as exc:  # rclpy's type and range errors for a -p override
                self.node.destroy_node()
                hint = _HINTS.get(s.name, _HINTS.get(type(s.default), "")) \
                    if isinstance(exc, ros.InvalidParameterTypeException) else ""
                raise ValueError(f"parameter {s.name}: {_first_line(exc)}{hint}") from None
        values = {s.name: self.node.get_parameter(s.name).value for s in SETTINGS}
        try:
            self.settings = check(values)
        except ValueError as exc:
            self.node.destroy_node()
            raise ValueError(f"parameter {exc}") from None
        self.map = None  # the current GridMap
        self.map_frame = "map"
        self._grid: tuple | None = None  # the last OccupancyGrid's contents, to re-read
        self.node.add_on_set_parameters_callback(self._check_parameters)
        self.node.add_post_set_parameters_callback(self._apply_parameters)
        latched = ros.QoSProfile(depth=1, history=ros.HistoryPolicy.KEEP_LAST,
                                 reliability=ros.ReliabilityPolicy.RELIABLE,
                                 durability=ros.DurabilityPolicy.TRANSIENT_LOCAL)
        self.node.create_subscription(ros.OccupancyGrid, "/map", self._on_map, latched)
        self.plans = self.node.create_publisher(ros.Path, "/plan", latched)
        self.node.create_service(ros.GetPlan, "~/get_plan", self._on_get_plan)
        self.log.info(f"ready: planner {self.settings['planner']}, robot radius "
                      f"{self.settings['robot_radius']:g} m; waiting for /map")

    # ----------------------------------------------------------------- parameters

    def _check_parameters(self, params) -> Any:
        values = {**self.settings, **{p.name: p.value for p in params}}
        try:
            check(values)
        except ValueError as exc:
            self.log.warning(f"parameter change refused: {exc}")
            return self.ros.SetParametersResult(successful=False, reason=str(exc))
        return self.ros.SetParametersResult(successful=True)

    def _apply_parameters(self, params) -> None:
        changed = {p.name: p.value for p in params}
        self.settings = {**self.settings, **changed}
        self.log.info("parameters set: " + ", ".join(f"{k} = {v!r}" for k, v in changed.items()))
        if "unknown" in changed and self._grid is not None:
            self.map = grid_map_of(*self._grid, unknown=self.settings["unknown"])

    # ----------------------------------------------------------------- the map

    def _on_map(self, msg) -> None:
        info = msg.info
        q = info.origin.orientation
        origin = (info.origin.position.x, info.origin.position.y, yaw_of(q.x, q.y, q.z, q.w))
        # info.resolution is a float32: 0.05 from a map's yaml arrives as 0.0500000007. Its
        # shortest decimal gives the yaml's value back, so cells sit where map_server put them.
        resolution = float(str(np.float32(info.resolution)))
        grid = (np.asarray(msg.data, dtype=np.int8), info.width, info.height, resolution,
                origin)
        try:
            new = grid_map_of(*grid, unknown=self.settings["unknown"])
        except ValueError as exc:
            self.log.warning(f"map on /map ignored, the previous one is kept: {exc}")
            return
        old = self.map
        self.map, self._grid = new, grid
        self.map_frame = msg.header.frame_id or "map"
        if old is not None and old.frame == new.frame and old.shape == new.shape:
            changed = int((old.blocked != new.blocked).sum())
            self.log.info(f"map update: {changed} cells changed, "
                          f"{int(new.blocked.sum())} cells blocked")
            return
        self.log.info(f"map {info.width} x {info.height} cells of {info.resolution:g} m in "
                      f"frame {self.map_frame!r}, origin ({origin[0]:g}, {origin[1]:g}) m, "
                      f"{int(new.blocked.sum())} cells blocked")

    # ----------------------------------------------------------------- requests

    def _on_get_plan(self, request, response):
        t0 = time.perf_counter()
        try:
            response.plan = self.answer(request)
        except BadRequest as exc:
            self.log.warning(f"get_plan: empty path: {exc}")
            response.plan = self._path_msg(np.zeros((0, 3)))
        except Exception as exc:  # never let a request end the node
            self.log.error(f"get_plan: empty path: unexpected {type(exc).__name__}: {exc}")
            response.plan = self._path_msg(np.zeros((0, 3)))
        ms = (time.perf_counter() - t0) * 1e3
        self.log.debug(f"get_plan answered in {ms:.1f} ms")
        return response

    def _pose(self, name: str, stamped) -> tuple[float, float, float | None]:
        """(x, y, yaw) of a request's pose; yaw None for an all-zero orientation."""
        frame = stamped.header.frame_id
        if frame != self.map_frame:
            raise BadRequest(f"{name}.header.frame_id is {frame!r}, expected the map's frame "
                             f"{self.map_frame!r} (the node does not transform poses)")
        p, q = stamped.pose.position, stamped.pose.orientation
        if not all(math.isfinite(v) for v in (p.x, p.y, p.z, q.x, q.y, q.z, q.w)):
            raise BadRequest(f"{name} pose must be finite, got position ({p.x}, {p.y}, {p.z}), "
                             f"orientation ({q.x}, {q.y}, {q.z}, {q.w})")
        yaw = yaw_of(q.x, q.y, q.z, q.w)
        return p.x, p.y, (yaw if math.isfinite(yaw) else None)

    def answer(self, request):
        """The ``nav_msgs/Path`` for a GetPlan request; :class:`BadRequest` if it has none."""
        if self.map is None:
            raise BadRequest("no map received on /map yet")
        sx, sy, start_yaw = self._pose("start", request.start)
        gx, gy, goal_yaw = self._pose("goal", request.goal)
        tol = request.tolerance
        if not (math.isfinite(tol) and tol >= 0):
            raise BadRequest(f"tolerance must be a finite number >= 0 (metres), got {tol}")
        kwargs = plan_arguments(self.settings)
        start = (sx, sy) if start_yaw is None else (sx, sy, start_yaw)
        goal = (gx, gy) if goal_yaw is None else (gx, gy, goal_yaw)
        try:
            result = plan(self.map, start, goal, goal_radius=tol or None,
                          spacing=self.settings["spacing"] or None, **kwargs)
        except (ValueError, TypeError) as exc:
            raise BadRequest(str(exc)) from None
        if result.path is None:
            raise BadRequest(f"no path from ({sx:g}, {sy:g}) to ({gx:g}, {gy:g}) m with "
                             f"{kwargs['planner']} ({result.failure})")
        poses = result.poses  # the plan's poses at the spacing, yaws from the request's
        msg = self._path_msg(poses)
        self.plans.publish(msg)
        self.log.info(f"plan: {len(poses)} poses, {result.length:.2f} m, cost "
                      f"{result.cost:.2f} m, {result.plan_time_ms:.1f} ms planning")
        return msg

    def _path_msg(self, poses: np.ndarray):
        msg = self.ros.Path()
        msg.header.frame_id = self.map_frame
        msg.header.stamp = self.node.get_clock().now().to_msg()
        out = []
        for x, y, yaw in poses.tolist():
            ps = self.ros.PoseStamped()
            ps.header = msg.header
            ps.pose.position.x, ps.pose.position.y = x, y
            o = ps.pose.orientation
            o.x, o.y, o.z, o.w = quaternion_of(yaw)
            out.append(ps)
        msg.poses = out
        return msg


#: What to write when ROS reads a -p value as another type than the parameter's.
_HINTS = {float: " (a double: write it with a decimal point, e.g. 0.0)",
          "budget": " (write 2000it for iterations, 0.5s for seconds)"}


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def main(ros_args: list[str]) -> int:
    """Run the node until SIGINT or SIGTERM (exit 0); 2 with a one-line message for a bad
    parameter or ROS argument, or without the ROS wheels."""
    try:
        return _run(ros_args)
    except KeyboardInterrupt:  # before ROS took over SIGINT (while starting up)
        print(f"[{NODE_NAME}] interrupted while starting", file=sys.stderr)
        return 130


def _run(ros_args: list[str]) -> int:
    try:
        ros = import_ros()
    except RosUnavailable as exc:
        print(f"srah: error: {exc}", flush=True, file=sys.stderr)
        return 2
    rclpy = ros.rclpy
    try:
        rclpy.init(args=["srah", *ros_args])
    except Exception as exc:  # a malformed --ros-args
        print(f"srah: error: ros-node: bad ROS arguments {ros_args!r}: {_first_line(exc)}",
              file=sys.stderr)
        return 2
    try:
        try:
            node = PlannerNode(ros)
        except ValueError as exc:
            print(f"srah: error: ros-node: {exc}", file=sys.stderr)
            return 2
        try:
            rclpy.spin(node.node)
        except (KeyboardInterrupt, ros.ExternalShutdownException):
            pass
        node.node.destroy_node()
        print(f"[{NODE_NAME}] shut down", file=sys.stderr)
    finally:
        rclpy.try_shutdown()
    return 0

