"""The simulation: the event field u(seed, t, cell), the dynamic-obstacle process, how an
agent moves along a plan, and the trial engine that owns time, events and metrics."""
