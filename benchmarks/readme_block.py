"""The benchmarks' outputs: ``--save FILE`` (the run as JSON) and ``--readme JSON README``
(a saved run written into its README block, between ``<!-- results:NAME -->`` markers)."""

from __future__ import annotations

import argparse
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


def output_options(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Add the benchmarks' ``--save FILE`` and ``--readme JSON README`` to ``parser``."""
    parser.add_argument("--save", metavar="FILE", help="also write the results as JSON to FILE")
    parser.add_argument("--readme", nargs=2, metavar=("JSON", "README"),
                        help="only write the README block from saved results, and exit")
    return parser


def save_report(path: str | None, report: dict) -> None:
    """Write ``report`` as JSON to ``path`` (its folder made if need be); nothing if None."""
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(report, indent=1) + "\n", encoding="utf-8")
        print(f"wrote {path}", file=sys.stderr)
