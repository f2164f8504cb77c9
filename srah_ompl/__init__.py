"""Risk-aware planning toolkit: worlds, dynamic obstacles, the trial engine, OMPL planners, experiments."""
