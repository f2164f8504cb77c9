"""The figures and the report drawn by two processes, the summaries kept between them, and
the plan-time verdict's paired ratio."""

import shutil
import statistics

from conftest import small_scenario

from srah_ompl.analysis import summary
from srah_ompl.analysis.outputs import write_outputs
from srah_ompl.analysis.report import paired_time_ratio
from srah_ompl.experiments.runner import run_scenario
from srah_ompl.experiments.store import ResultStore


def _stored(tmp_path, sub="a"):
    scenario = small_scenario(name="paper-table1", trials=40,
                              planners=[{"name": "bfs"}, {"name": "srah"}])
    with ResultStore(tmp_path / sub / "results.sqlite") as store:
        run_scenario(scenario, store, workers=1)
    return tmp_path / sub


def test_two_processes_write_what_one_writes(tmp_path):
    one = _stored(tmp_path)
    two = tmp_path / "b"
    two.mkdir()
    shutil.copy(one / "results.sqlite", two / "results.sqlite")
    write_outputs(one, workers=1)
    summary._MEMO.clear()
    write_outputs(two, workers=2)
    assert (one / "REPRODUCTION.md").read_text() == (two / "REPRODUCTION.md").read_text()
    assert sorted(p.name for p in (one / "figures").iterdir()) == \
        sorted(p.name for p in (two / "figures").iterdir())


def test_kept_summaries_are_copies_equal_to_fresh_ones(tmp_path):
    folder = _stored(tmp_path)
    with ResultStore(folder / "results.sqlite", readonly=True) as store:
        first = summary.summarise_scenario(store, "paper-table1")
        first[0]["planners"]["bfs"]["n"] = -1  # a caller's change stays its own
        kept = summary.summarise_scenario(store, "paper-table1")
        summary._MEMO.clear()
        fresh = summary.summarise_scenario(store, "paper-table1")
    assert kept == fresh and kept[0]["planners"]["bfs"]["n"] == 40


def test_the_paired_time_ratio_is_the_median_of_the_trials_own_ratios(tmp_path):
    folder = _stored(tmp_path)
    with ResultStore(folder / "results.sqlite", readonly=True) as store:
        times = {}
        for r in store.trials("paper-table1"):
            times.setdefault(r["label"], {})[r["trial"]] = r["plan_time_ms"]
        n, med, lo, hi = paired_time_ratio(store, "paper-table1")
    ratios = sorted(times["srah"][t] / times["bfs"][t] for t in times["bfs"])
    assert n == 40 and med == statistics.median(ratios)
    assert (lo, hi) == (ratios[13], ratios[26])  # 40 values: x_(14) and x_(27) at 95%
