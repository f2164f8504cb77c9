"""The README's result blocks are generated from docs/results.json and must match it."""

import json
from pathlib import Path

import pytest

from srah_ompl.analysis.readme import (
    BLOCKS,
    ReadmeError,
    readme_blocks,
    render_blocks,
    update_readme,
)

ROOT = Path(__file__).resolve().parents[1]


def test_readme_blocks_match_the_committed_results():
    doc = json.loads((ROOT / "docs" / "results.json").read_text(encoding="utf-8"))
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    found = readme_blocks(readme)
    assert set(found) == set(BLOCKS), "README.md lacks a results marker pair"
    expected = render_blocks(doc)
    for name in BLOCKS:
        assert found[name] == expected[name].rstrip("\n"), (
            f"README block {name!r} differs from docs/results.json: run "
            "`srah readme-tables DIR` on the results it came from")


def test_update_writes_between_markers_and_needs_them():
    text = "a\n<!-- results:table1 -->\nold\n<!-- /results:table1 -->\nb\n"
    out = update_readme(text, {"table1": "new\nlines"})
    assert out == "a\n<!-- results:table1 -->\nnew\nlines\n<!-- /results:table1 -->\nb\n"
    assert update_readme(out, {"table1": "new\nlines"}) == out
    with pytest.raises(ReadmeError, match="claims"):
        update_readme(text, {"claims": "x"})
