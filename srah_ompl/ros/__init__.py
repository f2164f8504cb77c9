"""ROS 2: the planning node ``srah_planner`` (``srah ros-node``), with the ``ros`` extra.

:mod:`~srah_ompl.ros.settings` (its parameters) and :mod:`~srah_ompl.ros.convert`
(occupancy grids and poses) import no ROS; :mod:`~srah_ompl.ros.node` imports ``rclpy``
only when a node is built.
"""
