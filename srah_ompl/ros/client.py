"""A Python client of the planning node: publish a map, ask for plans, set parameters.

Each client has its own ROS context (on ``domain_id``, or ``ROS_DOMAIN_ID``), so a program
can hold several, and every wait is bounded by ``timeout`` seconds. ROS is imported when a
client is built (the ``ros`` extra).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from srah_ompl.ros.node import NODE_NAME, import_ros

__all__ = ["PlanClient", "path_points"]


def path_points(path) -> np.ndarray:
    """The (k, 2) positions (x, y) of a ``nav_msgs/Path``'s poses, in metres."""
    return np.array([(p.pose.position.x, p.pose.position.y) for p in path.poses],
                    dtype=np.float64).reshape(-1, 2)


class PlanClient:
    """A client node, in a context of its own, of the node ``srah_planner``."""

    def __init__(self, domain_id: int | None = None, name: str = "srah_plan_client") -> None:
        ros = self.ros = import_ros()
        from rcl_interfaces.srv import SetParameters, SetParametersAtomically
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter

        self._parameter, self._set_one, self._set_all = (Parameter, SetParameters,
                                                         SetParametersAtomically)
        self.context = ros.rclpy.Context()
        ros.rclpy.init(context=self.context, domain_id=domain_id)
        self.node = ros.rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        latched = ros.QoSProfile(depth=1, history=ros.HistoryPolicy.KEEP_LAST,
                                 reliability=ros.ReliabilityPolicy.RELIABLE,
                                 durability=ros.DurabilityPolicy.TRANSIENT_LOCAL)
        self.maps = self.node.create_publisher(ros.OccupancyGrid, "/map", latched)
        self.get_plan = self.node.create_client(ros.GetPlan, f"/{NODE_NAME}/get_plan")
        self.set_one = self.node.create_client(SetParameters, f"/{NODE_NAME}/set_parameters")
        self.set_all = self.node.create_client(SetParametersAtomically,
                                               f"/{NODE_NAME}/set_parameters_atomically")

    def close(self) -> None:
        """End the client's node and context."""
        self.executor.shutdown()
        self.node.destroy_node()
        self.ros.rclpy.try_shutdown(context=self.context)

    def call(self, client, request, timeout: float = 60.0):
        """A service's answer; TimeoutError if the service is not up or does not answer."""
        if not client.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f"service {client.srv_name} not up within {timeout:g} s")
        future = client.call_async(request)
        self.executor.spin_until_future_complete(future, timeout_sec=timeout)
        if not future.done():
            raise TimeoutError(f"no answer from {client.srv_name} within {timeout:g} s")
        return future.result()

    def publish_map(self, occupancy: np.ndarray, resolution: float,
                    origin: tuple[float, float, float], frame: str = "map") -> None:
        """Publish an occupancy grid (int8 values, row 0 at the bottom) on ``/map``."""
        msg = self.ros.OccupancyGrid()
        msg.header.frame_id = frame
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.info.resolution = float(resolution)
        msg.info.height, msg.info.width = occupancy.shape
        msg.info.origin.position.x, msg.info.origin.position.y = map(float, origin[:2])
        msg.info.origin.orientation.z = math.sin(origin[2] / 2.0)
        msg.info.origin.orientation.w = math.cos(origin[2] / 2.0)
        msg.data = np.asarray(occupancy, dtype=np.int8).ravel().tolist()
        self.maps.publish(msg)

    def plan(self, start: tuple[float, float], goal: tuple[float, float],
             tolerance: float = 0.0, *, frame: str = "map", goal_yaw: float = 0.0,
             timeout: float = 60.0):
        """The node's ``nav_msgs/Path`` from ``start`` to ``goal`` (metres, in ``frame``)."""
        req = self.ros.GetPlan.Request()
        for ps, (x, y), yaw in ((req.start, start, 0.0), (req.goal, goal, goal_yaw)):
            ps.header.frame_id = frame
            ps.pose.position.x, ps.pose.position.y = float(x), float(y)
            ps.pose.orientation.z = math.sin(yaw / 2.0)
            ps.pose.orientation.w = math.cos(yaw / 2.0)
        req.tolerance = float(tolerance)
        return self.call(self.get_plan, req, timeout).plan

    def _parameters(self, values: dict[str, Any]) -> list:
        return [self._parameter(k, value=v).to_parameter_msg() for k, v in values.items()]

    def set_parameters(self, timeout: float = 60.0, **values: Any):
        """Set parameters together: one ``SetParametersResult``, all applied or none."""
        req = self._set_all.Request()
        req.parameters = self._parameters(values)
        return self.call(self.set_all, req, timeout).result

    def set_parameters_one_by_one(self, timeout: float = 60.0, **values: Any) -> list:
        """Set parameters in order, each checked on its own: one result per parameter."""
        req = self._set_one.Request()
        req.parameters = self._parameters(values)
        return list(self.call(self.set_one, req, timeout).results)
