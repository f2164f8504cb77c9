"""One stored trial replayed: the static map, the dynamic obstacles as they appear, the agent
and its replans, as a strip of frames (PNG/SVG) or an animated GIF.

The static map is rebuilt from the point's stored spec and the trial's seed
(:func:`srah_ompl.worlds.world.random_world`, as the runner built it). Frame k shows the agent at
``path[k]`` after the events of that time step: with events before the move (the default),
an event stored as ``[t, row, col]`` is visible from frame t; with events after the move,
from frame t + 1 (it appeared just after the move into ``path[t + 1]``). Transient obstacles
(``persistent = false``) are visible in that one frame only. A replan stored at step s
happened in frame s, before the move.

gids per frame k: ``replay-agent:{k}`` (Line2D at the agent's (x, y)), ``replay-dynamic:{k}``
(AxesImage, [row, col], unmasked where a dynamic obstacle stands), ``replay-trail:{k}``
(Line2D through path[0..k]), ``replay-replans:{k}`` (Line2D at the replan positions so far).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image
from matplotlib.colors import ListedColormap
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter, MaxNLocator, NullLocator

from srah_ompl.analysis.figures.maps import draw_map
from srah_ompl.analysis.figures.style import (
    bottom_legend,
    new_figure,
    planner_colour,
    styled,
)
from srah_ompl.analysis.paper import SRAH
from srah_ompl.base.files import make_folder, replacing_path
from srah_ompl.base.limits import shown
from srah_ompl.base.geometry import UNIT_FRAME, MapFrame
from srah_ompl.experiments.runner import world_for
from srah_ompl.experiments.scenario import WorldSpec
from srah_ompl.experiments.store import ResultStore

__all__ = ["TrialReplay", "load_trial", "trial_strip_figure", "write_trial_gif", "pick_frames",
           "pick_trial"]

DYNAMIC_COLOUR = "#000000"
#: Static obstacles a lighter grey here, so that the black dynamic ones stand out.
REPLAY_STATIC = "#a8a8a8"


@dataclass(frozen=True)
class TrialReplay:
    """A stored trial with its static map, ready to draw frame by frame."""

    scenario: str
    point: int
    label: str
    row: dict[str, Any]
    spec: dict[str, Any]
    blocked: np.ndarray
    start: tuple[int, int]
    goal: tuple[int, int]
    frame: MapFrame = UNIT_FRAME

    @property
    def path(self) -> np.ndarray:
        """The executed path in raster units (the store holds it in the map frame)."""
        return self.frame.points_to_raster(np.asarray(self.row["path"], dtype=float))

    @property
    def frames(self) -> int:
        """Frames 0..steps (one per position of the agent)."""
        return len(self.row["path"])

    def dynamic_at(self, k: int) -> np.ndarray:
        """(H, W) bool: cells blocked by dynamic obstacles in frame k."""
        dyn = self.spec["dynamics"]
        lag = 1 if dyn.get("timing", "before") == "after" else 0
        persistent = dyn.get("persistent", True)
        out = np.zeros_like(self.blocked)
        for t, r, c in self.row["events"]:
            v = t + lag
            if v == k or (persistent and v <= k):
                out[r, c] = True
        return out

    def new_at(self, k: int) -> list[tuple[int, int]]:
        """Cells whose dynamic obstacle first appears in frame k."""
        lag = 1 if self.spec["dynamics"].get("timing", "before") == "after" else 0
        return [(r, c) for t, r, c in self.row["events"] if t + lag == k]

    def replans_until(self, k: int) -> list[int]:
        return [s for s in self.row["replan_steps"] if s <= k]

    def outcome(self) -> str:
        r = self.row
        if r["success"]:
            return f"reached the goal in {r['steps']} steps"
        return f"failed ({r['failure']}) after {r['steps']} steps"


def load_trial(store: ResultStore, scenario: str, label: str, trial: int,
               point: int = 0) -> TrialReplay:
    """The stored trial with its map rebuilt; ValueError naming what does not exist."""
    if scenario not in store.scenario_names():
        raise ValueError(f"no scenario {scenario!r} in {store.path}; scenarios: "
                         f"{', '.join(store.scenario_names()) or 'none'}")
    specs = {p: s for p, _, s in store.points(scenario)}
    if point not in specs:
        raise ValueError(f"scenario {scenario!r} has no point {point}; points: "
                         f"{', '.join(map(str, specs))}")
    row = next(store.trials(scenario, point, label, with_paths=True, stream=0, trial=trial),
               None)  # its map: seed
    if row is None:
        idx = [r["trial"] for r in store.trials(scenario, point, label, stream=0)]
        if not idx:
            valid = sorted({r["label"] for r in store.trials(scenario, point)})
            raise ValueError(f"no planner labelled {label!r} in scenario {scenario!r}; valid "
                             f"labels: {', '.join(valid) or 'none'}")
        raise ValueError(f"no trial {trial} of {label!r} in scenario {scenario!r}; stored "
                         f"trials: {min(idx)}..{max(idx)} ({len(idx)} trials)")
    spec = specs[point]
    try:
        world = world_for(WorldSpec(**spec["world"]), row["seed"])
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{store.path}: points row (scenario {scenario!r}, point {point}), "
                         f"column spec: not a world this version can rebuild: "
                         f"{shown(str(exc), 100)}") from None
    h, w = world.blocked.shape
    for t, r, c in row["events"]:
        if not (r < h and c < w and t <= row["steps"] + 1):
            raise ValueError(f"{store.path}: trials row (scenario {scenario!r}, point {point}, "
                             f"label {label!r}, trial {trial}), column events: the event "
                             f"{[t, r, c]} lies off the {h} x {w} map or after the trial")
    return TrialReplay(scenario, point, label, row, spec, world.blocked, world.start_cell,
                       world.goal_cell, world.frame)


def pick_frames(rep: TrialReplay, max_frames: int = 6) -> list[int]:
    """Frames for a strip: the start, each replan (evenly thinned to fit), the last frame."""
    last = rep.frames - 1
    replans = sorted(set(rep.row["replan_steps"]) - {0, last})
    room = max(0, max_frames - 2)
    if len(replans) > room:
        idx = np.linspace(0, len(replans) - 1, room).round().astype(int) if room else []
        replans = [replans[i] for i in idx]
    return sorted({0, *replans, last})


def pick_trial(store: ResultStore, scenario: str, label: str = SRAH, point: int = 0,
               min_replans: int = 2) -> int | None:
    """The first successful trial with at least ``min_replans`` replans (else the first
    trial), for an illustrative replay."""
    first = None
    for r in store.trials(scenario, point, label, stream=0):
        first = r["trial"] if first is None else first
        if r["success"] and r["replans"] >= min_replans:
            return r["trial"]
    return first


def draw_frame(ax, rep: TrialReplay, k: int, *, title: bool = True) -> list:
    """Draw frame k of a replay onto ``ax``: the static map, then :func:`draw_moment`."""
    draw_map(ax, rep.blocked, gid_prefix=f"replay-{k}-", static_colour=REPLAY_STATIC)
    ax.set_xlabel("")
    ax.set_ylabel("")
    if rep.frame.is_unit or rep.frame.origin[2] != 0.0:
        ax.set_xticks([])
        ax.set_yticks([])
    else:  # a ROS map: the trial's surroundings, axes in metres
        metre_axes(ax, rep.frame)
        pts = np.vstack([rep.path, [[rep.goal[1] + 0.5, rep.goal[0] + 0.5]]])
        pad = rep.frame.length_to_raster(TRIAL_MARGIN_M)
        (x0, y0), (x1, y1) = pts.min(axis=0) - pad, pts.max(axis=0) + pad
        side = max(x1 - x0, y1 - y0)
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        ax.set_xlim(cx - side / 2, cx + side / 2)
        ax.set_ylim(cy - side / 2, cy + side / 2)
    ax.plot(rep.goal[1] + 0.5, rep.goal[0] + 0.5, "*", color="black", ms=10, zorder=5)
    return draw_moment(ax, rep, k, title=title)


#: How much of a ROS map around a trial's path a replay shows (metres).
TRIAL_MARGIN_M = 1.5


def metre_axes(ax, frame: MapFrame) -> None:
    """Label the axes of a raster drawing in the map frame's metres (a map without yaw:
    x = origin_x + u * resolution, y likewise), a few ticks each."""
    ox, oy, _ = frame.origin
    k = frame.resolution
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_locator(MaxNLocator(5))
        axis.set_minor_locator(NullLocator())
    ax.xaxis.set_major_formatter(FuncFormatter(lambda u, _: f"{ox + u * k:.1f}"))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{oy + v * k:.1f}"))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_moment(ax, rep: TrialReplay, k: int, *, title: bool = True) -> list:
    """Draw what changes in frame k (obstacles that appeared, agent, trail, replans) and
    return those artists, so an animation can remove them before the next frame."""
    colour = planner_colour(rep.label)
    arts = []
    dyn = rep.dynamic_at(k)
    im = ax.imshow(np.ma.masked_where(~dyn, dyn.astype(float)), origin="lower",
                   extent=(0, rep.blocked.shape[1], 0, rep.blocked.shape[0]),
                   cmap=ListedColormap([DYNAMIC_COLOUR]), vmin=0, vmax=1, interpolation="nearest",
                   zorder=2)
    im.set_gid(f"replay-dynamic:{k}")
    arts.append(im)
    new = rep.new_at(k)
    if new:
        arts += ax.plot([c + 0.5 for _, c in new], [r + 0.5 for r, _ in new], "x", color="white",
                        ms=5, mew=1.5, zorder=3)
    path = rep.path
    arts += ax.plot(path[k:, 0], path[k:, 1], ":", color="#8a8a8a", lw=1.0, zorder=3)
    (trail,) = ax.plot(path[:k + 1, 0], path[:k + 1, 1], "-", color=colour, lw=2.0, zorder=4)
    trail.set_gid(f"replay-trail:{k}")
    steps = rep.replans_until(k)
    (rp,) = ax.plot(path[steps, 0] if steps else [], path[steps, 1] if steps else [], "o",
                    mfc="none", mec="black", ms=9, mew=1.3, zorder=5)
    rp.set_gid(f"replay-replans:{k}")
    (agent,) = ax.plot([path[k, 0]], [path[k, 1]], "o", color=colour, mec="black", ms=7,
                       mew=1.0, zorder=6)
    agent.set_gid(f"replay-agent:{k}")
    arts += [trail, rp, agent]
    if title:
        text = f"t = {k}"
        if k in rep.row["replan_steps"]:
            text += f": replan {rep.row['replan_steps'].index(k) + 1}"
        if k == rep.frames - 1:
            text += ": goal" if rep.row["success"] else f": {rep.row['failure']}"
        ax.set_title(text, fontsize=8)
    return arts


def _legend_handles(rep: TrialReplay) -> list[Line2D]:
    colour = planner_colour(rep.label)
    return [
        Line2D([], [], marker="o", color=colour, mec="black", ls="none", label=f"agent ({rep.label})"),
        Line2D([], [], color=colour, lw=2, label="path so far"),
        Line2D([], [], color="#9a9a9a", ls=":", label="path still to come"),
        Line2D([], [], marker="o", mfc="none", mec="black", ls="none", ms=8, label="replan"),
        Line2D([], [], marker="s", color=REPLAY_STATIC, ls="none", label="static obstacle"),
        Line2D([], [], marker="s", color=DYNAMIC_COLOUR, ls="none", label="dynamic obstacle"),
        Line2D([], [], marker="x", color="black", ls="none", label="appeared this step (white \u00d7)"),
    ]


def _heading(rep: TrialReplay) -> str:
    d = rep.spec["dynamics"]
    r = rep.row
    if d.get("obstacle_radius") is not None:  # physical events, in map units
        u = "m" if not rep.frame.is_unit else "cells"
        return (f"{rep.scenario}, trial {r['trial']} (seed {r['seed']}), {rep.label}: "
                f"{rep.outcome()}, {r['replans']} replans\np_dyn = {d['p_dyn']:g} per site, "
                f"discs of radius {d['obstacle_radius']:g} {u} within {d['spawn_distance']:g} {u}, "
                f"{'persistent' if d.get('persistent', True) else 'transient'}")
    return (f"{rep.scenario}, trial {r['trial']} (seed {r['seed']}), {rep.label}: {rep.outcome()}, "
            f"{r['replans']} replans\np_dyn = {d['p_dyn']:g}, {d.get('neighbourhood', 8)}-neighbourhood, "
            f"{'persistent' if d.get('persistent', True) else 'transient'}, events "
            f"{d.get('timing', 'before')} the move")


@styled
def trial_strip_figure(store: ResultStore, scenario: str, label: str, trial: int,
                       point: int = 0, frames: list[int] | None = None, max_frames: int = 6):
    """A strip of frames of one trial: the start, its replans and the end."""
    rep = load_trial(store, scenario, label, trial, point)
    frames = pick_frames(rep, max_frames) if frames is None else list(frames)
    cols = min(len(frames), 3)
    nrows = -(-len(frames) // cols)
    fig, axes = new_figure(max(2.5 * cols + 0.3, 5.0), 2.5 * nrows + (1.2 if cols > 2 else 1.6),
                           nrows=nrows, ncols=cols, squeeze=False)
    for ax, k in zip(axes.flat, frames):
        draw_frame(ax, rep, k)
    for ax in list(axes.flat)[len(frames):]:
        ax.set_visible(False)
    fig.suptitle(_heading(rep), fontsize=8.5 if cols > 2 else 7.5)
    bottom_legend(fig, _legend_handles(rep), ncol=4 if cols > 2 else 2)
    return fig


@styled
def write_trial_gif(store: ResultStore, scenario: str, label: str, trial: int,
                    out_gif: str | Path, point: int = 0, fps: int = 4,
                    dpi: int = 100, hold: int = 6) -> Path:
    """An animated GIF of one trial, one frame per time step (the last held ``hold`` frames).

    What stays (map, legend, headings) is drawn once; each frame redraws only what changes
    (:func:`draw_moment` and the axes' title) over a copy of it."""
    rep = load_trial(store, scenario, label, trial, point)
    out_gif = Path(out_gif)
    make_folder(out_gif.parent)
    fig, ax = new_figure(4.6, 5.4)
    fig.suptitle(_heading(rep), fontsize=7)
    bottom_legend(fig, _legend_handles(rep), ncol=2)
    arts = draw_frame(ax, rep, 0)
    fig.canvas.draw()
    fig.set_layout_engine("none")  # fix the layout so that frames do not jitter
    fig.set_dpi(dpi)
    canvas = fig.canvas
    title = ax.title.get_text()
    ax.title.set_text("")  # the background: everything but what changes
    for art in arts:
        art.set_visible(False)
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    ax.title.set_text(title)
    frames = []
    for k in range(rep.frames):
        if k:
            for art in arts:
                art.remove()
            arts = draw_moment(ax, rep, k)
        canvas.restore_region(background)
        for art in sorted(arts, key=lambda a: a.get_zorder()):
            art.set_visible(True)
            ax.draw_artist(art)
        ax.draw_artist(ax.title)
        frames.append(Image.frombuffer("RGBA", canvas.get_width_height(),
                                       bytes(canvas.buffer_rgba()), "raw", "RGBA", 0, 1))
    frames += [frames[-1]] * hold
    with replacing_path(out_gif) as tmp:
        frames[0].save(tmp, format="GIF", save_all=True, append_images=frames[1:],
                       duration=int(1000 / fps), loop=0)
    return out_gif
