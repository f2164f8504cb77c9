"""Experiments: scenario files, the runner that executes their trials on any executor, the
results database, the Moving AI ``.scen`` runner and the OMPL benchmark-log export."""
