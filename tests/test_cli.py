"""The `srah` command: summaries, JSON output, reports and usage errors."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import run_isolated

from srah_ompl.planners.registry import choices_of, is_continuous
from srah_ompl.cli import main

ROOT = Path(__file__).resolve().parents[1]

PLANNER_KEYS = {"n", "successes", "success_rate", "ci_low", "ci_high", "steps_mean",
                "steps_std", "plan_time_ms_mean", "plan_time_ms_std", "replans_mean", "failures"}

SMALL = """
name = "cli-small"
trials = 30
[world]
size = 10
density = 0.2
[dynamics]
p_dyn = {p_dyn}
[[planners]]
name = "bfs"
[[planners]]
name = "srah"
label = "srah-w2"
weight = 2.0
"""


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def srah(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "srah_ompl", *args], capture_output=True,
                          text=True, timeout=timeout)


def test_run_json_has_the_documented_keys_and_counts(tmp_path, capsys):
    path = write(tmp_path, SMALL.format(p_dyn=0.06))
    assert main(["run", path, "--out", str(tmp_path / "o"), "--json", "--workers", "1"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["scenario"] == "cli-small" and doc["params"] == {}
    assert set(doc["planners"]) == {"bfs", "srah-w2"}
    for s in doc["planners"].values():
        assert PLANNER_KEYS <= set(s)
        assert s["n"] == 30 and s["successes"] == round(s["success_rate"] * 30)
        assert s["ci_low"] <= s["success_rate"] <= s["ci_high"]
        assert sum(s["failures"].values()) == 30 - s["successes"]
    (pair,) = doc["paired"]
    assert (pair["a"], pair["b"]) == ("bfs", "srah-w2") and 0 <= pair["p_value"] <= 1


def test_trials_override_and_sweep_give_a_json_list(tmp_path, capsys):
    path = write(tmp_path, SMALL.format(p_dyn="[0.0, 0.1]"))
    assert main(["run", path, "--out", str(tmp_path / "o"), "--json", "--trials", "7",
                 "--workers", "1"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [d["params"] for d in doc] == [{"p_dyn": 0.0}, {"p_dyn": 0.1}]
    assert all(s["n"] == 7 for d in doc for s in d["planners"].values())


def test_run_prints_a_table_per_planner(tmp_path, capsys):
    path = write(tmp_path, SMALL.format(p_dyn=0.06))
    assert main(["run", path, "--out", str(tmp_path / "o"), "--quiet", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "success % [95% CI]" in out and "srah-w2" in out and "McNemar" in out


@pytest.mark.parametrize("args, message", [
    (["run", "missing.toml"], "missing.toml: no such scenario file"),
    (["run", "paper-table1", "--trials", "0"], "expected a positive integer"),
    (["run", "paper-table1", "--workers", "x"], "expected a positive integer"),
    (["report", "nowhere"], "nowhere: no results.sqlite"),
    (["frobnicate"], "invalid choice"),
])
def test_usage_errors_exit_2_without_traceback(args, message):
    r = srah(*args)
    assert r.returncode == 2
    assert message in r.stderr
    assert "Traceback" not in r.stderr


def test_bad_scenario_value_exits_2_naming_file_and_key(tmp_path):
    path = write(tmp_path, SMALL.format(p_dyn=2.0))
    r = srah("run", path, "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "s.toml: [dynamics] p_dyn must be in [0, 1], got 2.0" in r.stderr


def test_reproduce_quick_writes_a_report_that_says_it_is_quick(tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["reproduce", "--quick", "--out", str(out), "--quiet", "--workers", "2"]) == 0
    text = (out / "REPRODUCTION.md").read_text(encoding="utf-8")
    assert "Quick run" in text and "## Table 1" in text and "## Claims" in text
    assert "## Density ablation" in text and "## Sensitivity" in text
    assert "with transient obstacles (each lasts one time step)" in text
    for verdict in ("**reproduced**", "**cannot hold**"):
        assert verdict in text
    figures = {p.name for p in (out / "figures").iterdir()}
    for stem in ("fig1-success", "fig2-steps", "fig3-overhead", "fig4-example-map",
                 "fig4b-example-map-continuous", "fig5-density", "fig5b-density-transient",
                 "fig6-paired", "fig7-planners", "fig8-replay", "fig9-sensitivity"):
        assert {f"{stem}.png", f"{stem}.svg"} <= figures, stem
        assert f"figures/{stem}.png" in text
    assert "fig8-replay.gif" in figures
    (out / "REPRODUCTION.md").unlink()
    assert main(["report", str(out)]) == 0
    assert "Quick run" in (out / "REPRODUCTION.md").read_text(encoding="utf-8")


def test_budget_on_the_command_line_sets_every_ompl_planner(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["run", "continuous-vs-grid", "--trials", "2", "--budget", "300", "--out",
                 str(out), "--json", "--workers", "1"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert {"srah", "rrtstar-risk", "rrtstar-length", "prmstar-risk", "fmt-risk"} <= set(doc["planners"])
    from srah_ompl.experiments.store import ResultStore

    with ResultStore(out / "results.sqlite") as store:
        specs = store.planner_specs("continuous-vs-grid", 0)
    assert {s["budget"] for s in specs.values() if is_continuous(s["name"])} == {"300"}
    readme, summary = tmp_path / "README.md", tmp_path / "results.json"
    readme.write_text((ROOT / "README.md").read_text(encoding="utf-8"), encoding="utf-8")
    summary.write_text((ROOT / "docs" / "results.json").read_text(encoding="utf-8"),
                       encoding="utf-8")
    assert main(["readme-tables", str(out), "--only", "continuous", "--readme", str(readme),
                 "--json", str(summary)]) == 0
    capsys.readouterr()
    old, new = (json.loads((ROOT / "docs" / "results.json").read_text(encoding="utf-8")),
                json.loads(summary.read_text(encoding="utf-8")))
    assert {k: v for k, v in new.items() if k != "continuous"} == \
        {k: v for k, v in old.items() if k != "continuous"}
    assert new["continuous"]["planners"]["theta-risk"]["n"] == 2
    assert "| `theta-risk` | 2 |" in readme.read_text(encoding="utf-8")
    assert main(["run", "continuous-vs-grid", "--budget", "lots", "--out", str(out)]) == 2
    assert "--budget: not a budget: 'lots'" in capsys.readouterr().err


def test_figures_and_show_trial_commands(tmp_path, capsys):
    path = write(tmp_path, SMALL.format(p_dyn=0.1))
    out = tmp_path / "o"
    assert main(["run", path, "--out", str(out), "--quiet", "--workers", "1"]) == 0
    assert main(["figures", str(out), "--no-gif"]) == 0
    assert (out / "figures" / "fig7-planners-cli-small.png").is_file()
    gif = tmp_path / "t.gif"
    assert main(["show-trial", str(out), "--planner", "srah-w2", "--trial", "3", "--gif", str(gif)]) == 0
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    capsys.readouterr()
    assert main(["show-trial", str(out), "--planner", "nope", "--trial", "3"]) == 2
    err = capsys.readouterr().err
    assert "nope" in err and "srah-w2" in err
    assert main(["figures", str(tmp_path / "empty")]) == 2


def test_a_worker_that_dies_gives_a_message_not_a_traceback(tmp_path):
    """A native crash in a worker (here: the worker kills itself) ends the run with a message
    and exit code 1; running the command again completes the scenario."""
    path = write(tmp_path, SMALL.format(p_dyn=0.06))
    out_dir = tmp_path / "o"
    out = run_isolated(f"""
        import os, signal, sys
        import srah_ompl.experiments.runner as runner
        from srah_ompl.cli import main
        real, main_pid = runner.run_chunk, os.getpid()
        def run_chunk(name, point, entry, work):
            if entry["label"] == "srah-w2" and os.getpid() != main_pid:
                os.kill(os.getpid(), signal.SIGKILL)
            return real(name, point, entry, work)
        runner.run_chunk = run_chunk  # the forked workers inherit it
        sys.exit(main(["run", {path!r}, "--out", {str(out_dir)!r}, "--workers", "2", "--quiet"]))
    """)
    assert out.returncode == 1, out.stderr
    assert "a worker process died" in out.stderr and "Traceback" not in out.stderr
    assert main(["run", path, "--out", str(out_dir), "--workers", "1", "--quiet"]) == 0


@pytest.mark.parametrize("command", ["figures", "report"])
def test_figures_and_report_refuse_a_database_without_trials(tmp_path, capsys, command):
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "results.sqlite").write_bytes(b"")
    assert main([command, str(empty)]) == 2
    assert f"{empty / 'results.sqlite'}: holds no trials yet" in capsys.readouterr().err
    assert (empty / "results.sqlite").stat().st_size == 0  # not written into
    assert sorted(p.name for p in empty.iterdir()) == ["results.sqlite"]
    from srah_ompl.experiments.store import ResultStore

    with ResultStore(tmp_path / "schema" / "results.sqlite"):  # the schema, no trial
        pass
    assert main([command, str(tmp_path / "schema")]) == 2
    assert "holds no trials yet" in capsys.readouterr().err
    assert not (tmp_path / "schema" / "figures").exists()


def test_reproduce_continuous_skips_ros_dynamic_without_its_maps(tmp_path):
    """Without SRAH_MAP_PATH, `srah reproduce --continuous` runs the rest, says in one line
    that it skips ros-dynamic, and the report says so (a small run: Table 1 alone, no
    figures)."""
    out = tmp_path / "rep"
    r = run_isolated(f"""
        import os, sys
        os.environ.pop("SRAH_MAP_PATH", None)
        import srah_ompl.cli as cli
        cli.PAPER_SCENARIOS = ("paper-table1",)
        cli.CONTINUOUS_SCENARIOS = ("ros-dynamic",)
        import srah_ompl.analysis.figures.commands as figures
        figures.figures_command = lambda out_dir, **kw: []  # not what is tested here
        sys.exit(cli.main(["reproduce", "--continuous", "--quick", "--out", {str(out)!r},
                           "--quiet", "--workers", "1"]))
        """, timeout=300)
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if "ros-dynamic" in ln]
    assert len(lines) == 1 and lines[0].startswith("skipping ros-dynamic: ")
    assert "SRAH_MAP_PATH" in lines[0] and "Traceback" not in r.stderr
    text = (out / "REPRODUCTION.md").read_text(encoding="utf-8")
    assert "## Table 1" in text
    section = text.split("## Scenario `ros-dynamic`", 1)[1]
    assert section.lstrip().startswith("Skipped: its map files were not found; set SRAH_MAP_PATH")


def test_plan_help_lists_the_risk_models_of_the_planners_schema(capsys):
    assert main(["plan", "--help"]) == 0
    help_text = " ".join(capsys.readouterr().out.split())
    assert f"the risk model: {', '.join(choices_of('risk'))} (" in help_text
