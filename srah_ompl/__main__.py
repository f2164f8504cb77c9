"""`python -m srah_ompl` runs the `srah` command."""

from srah_ompl.cli import run

run()
