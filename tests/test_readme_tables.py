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


def _rewrite_only(tmp_path, scenario, only):
    """Run ``scenario``, rewrite copies of the committed results and README with ``only``;
    (committed document, new document, README blocks before, after)."""
    from srah_ompl.analysis.readme import write_readme_tables
    from srah_ompl.experiments.runner import run_scenario
    from srah_ompl.experiments.store import ResultStore

    with ResultStore(tmp_path / "r" / "results.sqlite") as store:
        run_scenario(scenario, store, workers=1)
    committed = json.loads((ROOT / "docs" / "results.json").read_text(encoding="utf-8"))
    json_path, readme = tmp_path / "results.json", tmp_path / "README.md"
    json_path.write_text(json.dumps(committed), encoding="utf-8")
    readme.write_text((ROOT / "README.md").read_text(encoding="utf-8"), encoding="utf-8")
    write_readme_tables(tmp_path / "r", readme, json_path, only=only)
    doc = json.loads(json_path.read_text(encoding="utf-8"))
    before = readme_blocks((ROOT / "README.md").read_text(encoding="utf-8"))
    return committed, doc, before, readme_blocks(readme.read_text(encoding="utf-8"))


def test_only_paper_rewrites_the_paper_blocks_and_keeps_the_shut_in_and_continuous_ones(
        tmp_path):
    from conftest import small_scenario

    scenario = small_scenario(name="paper-table1", trials=8,
                              planners=[{"name": "bfs"}, {"name": "srah"}])
    committed, doc, before, after = _rewrite_only(tmp_path, scenario, "paper")
    assert doc["ours"] == committed["ours"] and doc["continuous"] == committed["continuous"]
    assert doc["main"] == "paper-table1"
    assert doc["runs"]["paper-table1"]["planners"]["bfs"]["n"] == 8
    assert after["ours"] == before["ours"] and after["continuous"] == before["continuous"]
    assert after["table1"] == render_blocks(doc)["table1"].rstrip("\n") != before["table1"]


def test_only_ours_rewrites_the_shut_in_block_alone(tmp_path):
    from conftest import small_scenario

    from srah_ompl.analysis.readme import ours_only
    from srah_ompl.experiments.store import ResultStore

    scenario = small_scenario(name="shut-in-heldout", trials=6,
                              planners=[{"name": "shut-in"}, {"name": "srah"}, {"name": "bfs"}])
    committed, doc, before, after = _rewrite_only(tmp_path, scenario, "ours")
    assert {k: v for k, v in doc.items() if k != "ours"} == \
        {k: v for k, v in committed.items() if k != "ours"}
    assert doc["ours"]["heldout"]["planners"]["shut-in"]["n"] == 6
    assert "robustness" not in doc["ours"]
    assert {b: after[b] for b in BLOCKS if b != "ours"} == \
        {b: before[b] for b in BLOCKS if b != "ours"}
    assert after["ours"] == render_blocks(doc)["ours"].rstrip("\n") != before["ours"]
    with ResultStore(tmp_path / "empty.sqlite") as empty, \
            pytest.raises(ReadmeError, match="no shut-in-heldout run"):
        ours_only(empty, committed)
