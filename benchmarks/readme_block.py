"""Writing a benchmark's saved run into its README block (between ``<!-- results:NAME -->``
markers), as the benchmarks' ``--readme JSON README`` options do."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

from srah_ompl.analysis.readme import ReadmeError, update_readme


def write_readme_block(json_path: str, readme: str, block: str, render: Callable[[dict], str],
                       prog: str) -> int:
    """Render the run saved in ``json_path`` into block ``block`` of ``readme``; 0, or 2
    with a one-line message when a file cannot be read or written, is not JSON, or the
    README lacks the block's markers."""
    path = Path(readme)
    try:
        report = json.loads(Path(json_path).read_text(encoding="utf-8"))
        text = update_readme(path.read_text(encoding="utf-8"), {block: render(report)})
        path.write_text(text, encoding="utf-8")
    except (OSError, ValueError, ReadmeError) as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return 2
    return 0
