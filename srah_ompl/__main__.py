"""`python -m srah_ompl` runs the `srah` command."""

import sys

from srah_ompl.cli import main

sys.exit(main())
