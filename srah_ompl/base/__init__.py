"""The bottom layer: geometry of cells and points, exact segment geometry over the raster,
risk models and the risk field, the robot footprint, clearance, the planner interface and
typed settings (no planner: the planners declare theirs). Pure numpy and numba; nothing here imports OMPL or anything above."""
