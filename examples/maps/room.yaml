# A 5 m x 3 m room drawn by make_room.py (a ROS map_server map, metres).
image: room.pgm
resolution: 0.05
origin: [-2.5, -1.5, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
