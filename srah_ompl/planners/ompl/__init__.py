"""OMPL planners: the state space and exact validators over the raster, the risk objective,
the planners behind the planner interface, and PRM* with our own query. The only package of
the project that imports ``ompl``."""
