"""Figures: what each one plots equals what the results database says, read back from the
Figure's artists; saving gives real PNG and SVG files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

import grid
from srah_ompl.analysis.figures import (
    CAPTIONS,
    comparison_figure,
    continuous_map_figure,
    density_figure,
    draw_all,
    example_map_figure,
    example_seed,
    figures_markdown,
    overhead_figure,
    paired_figure,
    save_figure,
    sensitivity_figure,
    show_trial,
    steps_figure,
    success_figure,
    trial_strip_figure,
)
from srah_ompl.analysis.figures.commands import figures_command, show_trial_command
from srah_ompl.analysis.figures.maps import example_paths
from srah_ompl.analysis.figures.markdown import caption_for
from srah_ompl.analysis.figures.replay import load_trial
from srah_ompl.analysis.figures.style import OKABE_ITO, PLANNER_COLOURS, planner_colour
from srah_ompl.analysis.paper import TABLE1
from srah_ompl.analysis.report import SKIPPED_META, render_report
from srah_ompl.analysis.stats import bootstrap_mean_ci, mcnemar_exact, wilson_interval
from srah_ompl.experiments.runner import run_scenario
from srah_ompl.experiments.scenario import parse_scenario
from srah_ompl.experiments.store import ResultStore
from srah_ompl.worlds.world import random_world

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PLANNERS = [{"name": "bfs"}, {"name": "srah"}, {"name": "greedy"}, {"name": "greedy-walk"}]


def _scenario(name, trials, world, dynamics, planners=PLANNERS):
    return parse_scenario({"name": name, "trials": trials, "seed": 0, "t_max": 300,
                           "world": world, "dynamics": dynamics, "planners": planners},
                          f"{name}.toml")


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """A small database with the four paper scenarios (tiny) and one scenario of ours."""
    path = tmp_path_factory.mktemp("figdb") / "results.sqlite"
    st = ResultStore(path)
    for sc in (
        _scenario("paper-table1", 30, {"size": 10, "density": 0.2}, {"p_dyn": 0.06}),
        _scenario("paper-density", 10, {"size": 8, "density": [0.1, 0.3]},
                  {"p_dyn": [0.0, 0.06]}),
        _scenario("sensitivity", 12, {"size": 10, "density": 0.2},
                  {"p_dyn": 0.08, "persistent": [True, False], "timing": ["before", "after"]},
                  planners=[{"name": "bfs"}, {"name": "srah"}]),
        _scenario("extra", 8, {"size": 8, "density": 0.15}, {"p_dyn": 0.05},
                  planners=[{"name": "bfs"}, {"name": "srah", "label": "srah-w2", "weight": 2.0}]),
    ):
        run_scenario(sc, st, workers=1)
    yield st
    st.close()


def rows(store, scenario, label, point=0, **kw):
    return list(store.trials(scenario, point, label, **kw))


def gid(fig, name):
    found = fig.findobj(lambda a: a.get_gid() == name)
    assert len(found) == 1, f"{name}: {len(found)} artists"
    return found[0]


def interval(fig, name, horizontal=False):
    """(low, high) of an interval drawn as one vertical (or horizontal) segment."""
    (seg,) = gid(fig, name).get_segments()
    (x0, y0), (x1, y1) = seg
    if horizontal:
        assert y0 == y1
        return x0, x1
    assert x0 == x1
    return y0, y1


def assert_saves(fig, tmp_path, stem="f"):
    png, svg = save_figure(fig, tmp_path, stem)
    data = png.read_bytes()
    assert data.startswith(PNG_SIGNATURE) and len(data) > 1000
    with Image.open(png) as im:
        assert im.info.get("dpi", (150, 150))[0] == pytest.approx(150, abs=1)
    assert svg.read_text(encoding="utf-8").lstrip().startswith("<?xml")


# -- style ---------------------------------------------------------------------------------
def test_each_label_has_one_palette_colour_everywhere():
    palette = set(OKABE_ITO.values())
    assert set(PLANNER_COLOURS.values()) <= palette
    grid_set = ["bfs", "srah", "greedy", "greedy-walk"]
    continuous_set = ["bfs", "srah", "rrtstar-risk", "rrtstar-length", "informed_rrtstar-risk",
                      "bitstar-risk", "fmt-risk", "prmstar-risk"]
    for labels in (grid_set, continuous_set):
        assert len({planner_colour(lb) for lb in labels}) == len(labels)
    assert planner_colour("srah") == OKABE_ITO["bluish green"]
    assert planner_colour("bfs") == OKABE_ITO["blue"]
    for label in ("fmt-risk", "bitstar-risk", "x"):
        assert planner_colour(label) in palette
        assert planner_colour(label) == planner_colour(label)


# -- 1. success ----------------------------------------------------------------------------
def test_success_bars_and_wilson_intervals_match_the_database(store, tmp_path):
    fig = success_figure(store, scenarios=("paper-table1", "paper-table1-2000"))
    for label in ("bfs", "srah", "greedy", "greedy-walk"):
        rs = rows(store, "paper-table1", label)
        k, n = sum(r["success"] for r in rs), len(rs)
        assert n == 30
        assert gid(fig, f"success-bar:paper-table1:{label}").get_height() == pytest.approx(100 * k / n)
        lo, hi = wilson_interval(k, n)
        assert interval(fig, f"success-err:paper-table1:{label}") == pytest.approx((100 * lo, 100 * hi))
        key = "greedy" if label.startswith("greedy") else label
        assert gid(fig, f"success-paper:{label}").get_height() == TABLE1[key]["success"]
    assert fig.axes[0].get_ylim() == (0, 100)
    assert "95% Wilson" in fig.axes[0].get_title()
    assert_saves(fig, tmp_path)


# -- 2. steps ------------------------------------------------------------------------------
def test_steps_violins_hold_the_successful_trials(store, tmp_path):
    fig = steps_figure(store, "paper-table1")
    for label in ("bfs", "srah"):
        steps = sorted(r["steps"] for r in rows(store, "paper-table1", label) if r["success"])
        assert len(steps) >= 2
        dots = gid(fig, f"steps-points:{label}").get_offsets()[:, 1]
        assert sorted(dots.tolist()) == steps
        body = gid(fig, f"steps-violin:{label}").get_paths()[0].vertices[:, 1]
        assert (body.min(), body.max()) == pytest.approx((steps[0], steps[-1]))
        assert gid(fig, f"steps-median:{label}").get_ydata()[0] == pytest.approx(np.median(steps))
        assert gid(fig, f"steps-mean:{label}").get_ydata()[0] == pytest.approx(np.mean(steps))
        assert gid(fig, f"steps-paper:{label}").get_ydata()[0] == TABLE1[label]["steps_mean"]
    assert_saves(fig, tmp_path)


# -- 3. overhead ---------------------------------------------------------------------------
def test_overhead_points_and_both_bootstrap_intervals(store, tmp_path):
    fig = overhead_figure(store, "paper-table1")
    for label in ("bfs", "srah", "greedy"):
        rs = rows(store, "paper-table1", label)
        replans = [r["replans"] for r in rs]
        times = [r["plan_time_ms"] for r in rs]
        pt = gid(fig, f"overhead-ours:{label}")
        assert pt.get_xdata()[0] == pytest.approx(np.mean(replans))
        assert pt.get_ydata()[0] == pytest.approx(np.mean(times))
        assert interval(fig, f"overhead-xerr:{label}", True) == pytest.approx(bootstrap_mean_ci(replans))
        assert interval(fig, f"overhead-yerr:{label}") == pytest.approx(bootstrap_mean_ci(times))
        paper = gid(fig, f"overhead-paper:{label}")  # greedy: shared with greedy-walk
        assert (paper.get_xdata()[0], paper.get_ydata()[0]) == (TABLE1[label]["replans"],
                                                                  TABLE1[label]["time_mean"])
    assert "bootstrap" in fig.axes[0].get_title() and "n = 30" in fig.axes[0].get_title()
    assert_saves(fig, tmp_path)


# -- 4. example maps -----------------------------------------------------------------------
def _centres(cells):
    return np.column_stack([cells[:, 1] + 0.5, cells[:, 0] + 0.5])


def test_example_map_draws_the_first_seed_where_bfs_and_srah_differ(tmp_path):
    seed = example_seed(12, 0.2)
    for s in range(seed):
        p = example_paths(random_world(12, 0.2, s))
        assert p["bfs"] is None or p["srah"] is None or np.array_equal(p["bfs"], p["srah"])
    world = random_world(12, 0.2, seed)
    fig = example_map_figure(12, 0.2)
    b = grid.bfs(world.blocked, world.start_cell, world.goal_cell).cells
    a = grid.astar(world.blocked, world.start_cell, world.goal_cell, weight=1.2,
                   phi=grid.phi(world.blocked)).cells
    assert not np.array_equal(a, b)
    assert np.array_equal(gid(fig, "map-path:bfs").get_xydata(), _centres(b))
    assert np.array_equal(gid(fig, "map-path:srah").get_xydata(), _centres(a))
    assert np.array_equal(~gid(fig, "map-blocked").get_array().mask, world.blocked)
    phi_img = gid(fig, "map-phi").get_array()
    assert np.array_equal(phi_img.filled(-1)[~world.blocked], grid.phi(world.blocked)[~world.blocked])
    assert_saves(fig, tmp_path)


def test_continuous_map_draws_given_paths():
    pts = np.array([[0.5, 0.5], [3.0, 4.0], [11.5, 11.5]])
    fig = continuous_map_figure(12, 0.2, paths={"rrtstar-risk": pts, "rrtstar-length": None})
    assert np.array_equal(gid(fig, "map-path:rrtstar-risk").get_xydata(), pts)
    assert not fig.findobj(lambda a: a.get_gid() == "map-path:rrtstar-length")


def test_continuous_map_plans_with_ompl(tmp_path):
    ompl = pytest.importorskip("srah_ompl.planners.ompl.planners")
    seed = example_seed(12, 0.2)
    world = random_world(12, 0.2, seed)
    fig = continuous_map_figure(12, 0.2, budget=300)
    for objective in ("risk", "length"):
        expected, _, _ = ompl.plan_points(world.blocked, (0.5, 0.5), (11.5, 11.5),
                                          planner="rrtstar", objective=objective, budget=300, seed=0)
        assert expected is not None
        assert np.allclose(gid(fig, f"map-path:rrtstar-{objective}").get_xydata(), expected)
    assert_saves(fig, tmp_path)


# -- 5. density ----------------------------------------------------------------------------
def test_density_lines_and_intervals_per_dynamics_setting(store, tmp_path):
    fig = density_figure(store, "paper-density")
    points = store.points("paper-density")
    assert len(fig.axes) == 2
    for p_dyn in (0.0, 0.06):
        for label in ("bfs", "srah", "greedy-walk"):
            line = gid(fig, f"density:{p_dyn:g}:{label}")
            pts = sorted((params["density"], p) for p, params, _ in points
                         if params["p_dyn"] == p_dyn)
            expected = []
            for d, p in pts:
                rs = rows(store, "paper-density", label, p)
                k, n = sum(r["success"] for r in rs), len(rs)
                expected.append(100 * k / n)
                lo, hi = wilson_interval(k, n)
                assert interval(fig, f"density-err:{p_dyn:g}:{label}:{d:g}") == pytest.approx(
                    (100 * lo, 100 * hi))
            assert line.get_ydata().tolist() == pytest.approx(expected)
            step = 0.3 - 0.1
            assert line.get_xdata() == pytest.approx([d for d, _ in pts], abs=0.15 * step)
    assert all(ax.get_ylim() == (0, 100) for ax in fig.axes)
    assert_saves(fig, tmp_path)


# -- 6. paired -----------------------------------------------------------------------------
def test_paired_outcomes_count_the_same_trials(store, tmp_path):
    fig = paired_figure(store, scenarios=("paper-table1",))
    s = {r["trial"]: r["success"] for r in rows(store, "paper-table1", "srah")}
    b = {r["trial"]: r["success"] for r in rows(store, "paper-table1", "bfs")}
    counts = {"both": 0, "a_only": 0, "b_only": 0, "neither": 0}
    for t in s:
        key = {(1, 1): "both", (1, 0): "a_only", (0, 1): "b_only", (0, 0): "neither"}[(s[t], b[t])]
        counts[key] += 1
    for key, n in counts.items():
        assert gid(fig, f"paired:paper-table1:{key}").get_width() == n
    p = mcnemar_exact(counts["a_only"], counts["b_only"])
    assert f"p = {p:.3g}" in fig.axes[0].get_title()
    assert_saves(fig, tmp_path)


# -- 7. planners compared ------------------------------------------------------------------
def test_comparison_panels_match_the_trials(store, tmp_path):
    fig = comparison_figure(store, "extra")
    solved = [{(r["stream"], r["trial"]) for r in rows(store, "extra", lb) if r["success"]}
              for lb in ("bfs", "srah-w2")]
    common = solved[0] & solved[1]
    for label in ("bfs", "srah-w2"):
        rs = rows(store, "extra", label)
        wins = [r for r in rs if (r["stream"], r["trial"]) in common]
        k = sum(1 for r in rs if r["success"])
        n = len(rs)
        assert gid(fig, f"compare:success:{label}").get_width() == pytest.approx(100 * k / n)
        lo, hi = wilson_interval(k, n)
        assert interval(fig, f"compare-err:success:{label}", True) == pytest.approx((100 * lo, 100 * hi))
        cost = [r["distance"] + r["risk_integral"] for r in wins]
        expected = {"cost": cost, "risk_exposure": [r["risk_exposure"] for r in wins],
                    "plan_time_ms": [r["plan_time_ms"] for r in rs]}
        for metric, values in expected.items():
            art = gid(fig, f"compare:{metric}:{label}")
            v = art.get_width() if hasattr(art, "get_width") else art.get_xdata()[0]
            assert v == pytest.approx(np.mean(values))
            assert interval(fig, f"compare-err:{metric}:{label}", True) == pytest.approx(
                bootstrap_mean_ci(values))
    ticks = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    assert ticks == ["bfs (grid)", "srah-w2 (grid)"]
    assert "ds (cells)" in fig.axes[1].get_xlabel()  # the unit of the map's lengths
    assert_saves(fig, tmp_path)


def test_static_comparison_has_distinct_colours_a_fitting_title_and_the_solvable_share(tmp_path):
    planners = [{"name": "bfs"}, {"name": "srah"}, {"name": "astar-risk"}, {"name": "greedy"},
                {"name": "greedy-walk"}, {"name": "srah", "label": "srah-w2", "weight": 2.0},
                {"name": "astar", "label": "astar-a"}, {"name": "astar", "label": "astar-b"},
                {"name": "astar", "label": "astar-c"}, {"name": "astar", "label": "astar-d"}]
    st = ResultStore(tmp_path / "s.sqlite")
    run_scenario(_scenario("static", 25, {"size": 8, "density": 0.3}, {"p_dyn": 0.0},
                           planners=planners), st, workers=1)
    fig = comparison_figure(st, "static")
    colours = [gid(fig, f"compare:success:{p.get('label', p['name'])}").get_facecolor()
               for p in planners]
    assert len({tuple(c) for c in colours}) == len(planners)
    title = fig._suptitle.get_text()
    assert "T_max" not in title and "p_dyn" not in title and "static" in title
    maps = [random_world(8, 0.3, r["seed"]) for r in rows(st, "static", "bfs")]
    solvable = [grid.bfs(w.blocked, w.start_cell, w.goal_cell).found for w in maps]
    line = gid(fig, "compare:solvable")
    assert line.get_xdata()[0] == pytest.approx(100 * np.mean(solvable))
    # complete planners succeed exactly on the solvable maps
    bfs_rate = gid(fig, "compare:success:bfs").get_width()
    assert bfs_rate == pytest.approx(100 * np.mean(solvable))


# -- 8. replay -----------------------------------------------------------------------------
def _expected_dynamic(row, spec, k):
    lag = 1 if spec["dynamics"]["timing"] == "after" else 0
    cells = set()
    for t, r, c in row["events"]:
        if t + lag == k or (spec["dynamics"]["persistent"] and t + lag <= k):
            cells.add((r, c))
    return cells


@pytest.mark.parametrize("point", [0, 1, 2, 3])
def test_replay_frames_show_the_agent_and_the_obstacles_present(store, point):
    specs = {p: s for p, _, s in store.points("sensitivity")}
    row = max(rows(store, "sensitivity", "srah", point, with_paths=True),
              key=lambda r: (len(r["events"]), -r["trial"]))
    assert row["events"], "a trial with dynamic obstacles"
    rep = load_trial(store, "sensitivity", "srah", row["trial"], point)
    assert np.array_equal(rep.blocked, random_world(10, 0.2, row["seed"]).blocked)
    frames = list(range(rep.frames))
    fig = trial_strip_figure(store, "sensitivity", "srah", row["trial"], point, frames=frames)
    for k in frames:
        assert gid(fig, f"replay-agent:{k}").get_xydata()[0].tolist() == row["path"][k]
        img = gid(fig, f"replay-dynamic:{k}").get_array()
        shown = {tuple(rc) for rc in np.argwhere(~np.ma.getmaskarray(img))}
        assert shown == _expected_dynamic(row, specs[point], k)
        trail = gid(fig, f"replay-trail:{k}").get_xydata()
        assert trail.tolist() == row["path"][:k + 1]
        replans = gid(fig, f"replay-replans:{k}").get_xydata()
        assert replans.tolist() == [row["path"][s] for s in row["replan_steps"] if s <= k]


def test_load_trial_reads_that_trial_and_names_what_is_missing(store):
    stored = rows(store, "sensitivity", "srah", 1, with_paths=True)
    stream0 = [r for r in stored if r.get("stream", 0) == 0]
    for r in stream0[:3]:
        assert load_trial(store, "sensitivity", "srah", r["trial"], 1).row == r
    trials = sorted(r["trial"] for r in stream0)
    with pytest.raises(ValueError, match=rf"no trial 999 of 'srah' .* stored trials: "
                                         rf"{trials[0]}\.\.{trials[-1]} \({len(trials)} trials\)"):
        load_trial(store, "sensitivity", "srah", 999, 1)
    with pytest.raises(ValueError, match="no planner labelled 'nope' .* valid labels: .*srah"):
        load_trial(store, "sensitivity", "nope", 0, 1)


def test_replay_strip_and_gif_are_written(store, tmp_path):
    row = min((r for r in rows(store, "paper-table1", "srah", with_paths=True)
               if r["replans"] and r["success"]), key=lambda r: r["steps"])
    written = show_trial(store, "paper-table1", "srah", row["trial"], tmp_path / "t.png",
                         gif=tmp_path / "t.gif")
    assert written == [tmp_path / "t.png", tmp_path / "t.gif"]
    assert (tmp_path / "t.png").read_bytes().startswith(PNG_SIGNATURE)
    with Image.open(tmp_path / "t.gif") as im:
        assert im.format == "GIF"
        # one frame per step; the encoder merges the identical frames that hold the end
        assert 2 <= im.n_frames <= row["steps"] + 1 + 6


# -- 9. sensitivity ------------------------------------------------------------------------
def test_sensitivity_gap_and_its_bootstrap_interval(store, tmp_path):
    fig = sensitivity_figure(store, "sensitivity")
    for p, _, _ in store.points("sensitivity"):
        s = {r["trial"]: r["success"] for r in rows(store, "sensitivity", "srah", p)}
        b = {r["trial"]: r["success"] for r in rows(store, "sensitivity", "bfs", p)}
        d = [s[t] - b[t] for t in sorted(s)]
        assert gid(fig, f"sensitivity:{p}").get_xdata()[0] == pytest.approx(100 * np.mean(d))
        lo, hi = bootstrap_mean_ci(d)
        assert interval(fig, f"sensitivity-err:{p}", True) == pytest.approx((100 * lo, 100 * hi))
    assert "bootstrap over paired trials" in fig.get_suptitle()
    assert_saves(fig, tmp_path)


# -- everything, and the commands ----------------------------------------------------------
def test_draw_all_writes_every_figure_the_data_allows(store, tmp_path):
    written = draw_all(store, tmp_path / "figs", gif=False, continuous=False)
    stems = {p.stem for p in written}
    assert stems == {"fig1-success", "fig2-steps", "fig3-overhead", "fig4-example-map",
                     "fig5-density", "fig6-paired", "fig7-planners", "fig7-planners-extra",
                     "fig8-replay", "fig9-sensitivity"}
    for p in written:
        assert p.is_file() and p.stat().st_size > 1000
        if p.suffix == ".png":
            assert p.read_bytes().startswith(PNG_SIGNATURE)
    assert {p.suffix for p in written} == {".png", ".svg"}
    md = figures_markdown(written, tmp_path)
    assert "![Task success per planner (paper's Fig. 1)](figs/fig1-success.png)" in md
    assert "[SVG](figs/fig1-success.svg)" in md
    assert md.count("![") == len(stems)
    assert all(stem in CAPTIONS for stem in stems if not stem.startswith("fig7-planners-"))


def test_draw_all_skips_missing_scenarios(tmp_path):
    with ResultStore(tmp_path / "only" / "results.sqlite") as st:
        run_scenario(_scenario("mine", 4, {"size": 8, "density": 0.1}, {"p_dyn": 0.0},
                               planners=[{"name": "bfs"}]), st, workers=1)
        written = draw_all(st, tmp_path / "out", gif=False, continuous=False)
    assert {p.stem for p in written} == {"fig4-example-map", "fig7-planners-mine"}


def test_commands_explain_what_is_missing(store, tmp_path):
    with pytest.raises(ValueError, match=f"{tmp_path}: no results.sqlite"):
        figures_command(tmp_path)
    folder = store.path.parent
    with pytest.raises(ValueError, match="valid labels: bfs, greedy, greedy-walk, srah, srah-w2"):
        show_trial_command(folder, "astar", 0)
    with pytest.raises(ValueError, match=r"no trial 99 .*stored trials: paper-table1 0\.\.29"):
        show_trial_command(folder, "srah", 99)
    with pytest.raises(ValueError, match=r"no trial 9 .*stored trials: 0\.\.7"):
        show_trial_command(folder, "bfs", 9, scenario="extra")
    with pytest.raises(ValueError, match="valid labels: bfs, srah-w2"):
        show_trial_command(folder, "srah", 0, scenario="extra")
    written = show_trial_command(folder, "bfs", 1)
    assert written == [folder / "figures" / "trial-paper-table1-bfs-1.png"]
    assert written[0].read_bytes().startswith(PNG_SIGNATURE)


def test_draw_all_draws_one_trial_of_a_map_scenario_in_metres(tmp_path):
    """A scenario of MAP_SCENARIOS (here a small ROS map under its name) gets a replay of
    one trial of `srah` on its last map, with axes in metres."""
    h, w = 24, 30
    blocked = np.zeros((h, w), bool)
    blocked[0, :] = blocked[-1, :] = blocked[:, 0] = blocked[:, -1] = True
    blocked[6:18, 14] = True
    image = np.where(np.flipud(blocked), 0, 254).astype(np.uint8)
    (tmp_path / "room.pgm").write_bytes(f"P5\n{w} {h}\n255\n".encode() + image.tobytes())
    (tmp_path / "room.yaml").write_text("image: room.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n"
                                        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    sc = parse_scenario({"name": "ros-dynamic", "trials": 2, "seed": 0, "t_max": 200,
                         "world": {"map": str(tmp_path / "room.yaml"), "start": [0.5, 0.5],
                                   "goal": [2.5, 1.9]},
                         "dynamics": {"p_dyn": 0.05},
                         "planners": [{"name": "bfs"}, {"name": "srah"}]}, "ros-dynamic.toml")
    with ResultStore(tmp_path / "db" / "results.sqlite") as st:
        run_scenario(sc, st, workers=1)
        written = draw_all(st, tmp_path / "out", gif=False, continuous=False)
        # its report section: lengths in metres, the paired statistics, and a skip noted
        st.set_meta(SKIPPED_META, json.dumps({"ros-dynamic": "its maps were not found"}))
        text = render_report(st).split("## Scenario `ros-dynamic`", 1)[1]
    assert "Skipped by the last `srah reproduce` (its maps were not found)" in text
    assert "| planner | it - srah, pp [Newcombe 95%] | only it | only srah | McNemar p |" in text
    assert "cost J (own, m)" in text and "least clearance (m)" in text
    stems = {p.stem for p in written}
    assert "fig9b-ros-dynamic-trial" in stems
    title, caption = caption_for("fig9b-ros-dynamic-trial")
    assert "ros-dynamic" in title and "metres" in title and caption
