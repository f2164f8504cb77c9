"""Worlds: a static occupancy map with a start and a goal (the paper's random maps and maps
read from files), and the map-file loaders (Moving AI, ROS map_server)."""
