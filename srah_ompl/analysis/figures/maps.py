"""Example maps (the paper's Fig. 4): obstacles, the risk phi, and the paths planners choose.

:func:`example_map_figure` draws the grid BFS and SRAH paths on a random 12 x 12 map, the
first seed (counting from 0) on which the two paths differ; :func:`continuous_map_figure`
draws the same map in continuous space with OMPL's RRT* under the risk and the length
objectives.

gids: ``map-blocked`` and ``map-phi`` (AxesImage; arrays indexed [row, col], row 0 at the
bottom), ``map-path:{label}`` (Line2D through the path's (x, y) vertices).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib import patheffects
from matplotlib.colors import LinearSegmentedColormap, ListedColormap
from matplotlib.lines import Line2D

import grid
from srah_ompl.analysis.figures.style import (
    RISK_COLOUR,
    STATIC_GREY,
    bottom_legend,
    new_figure,
    planner_colour,
    styled,
)
from srah_ompl.analysis.paper import BFS, RRTSTAR, SRAH
from srah_ompl.base.raster import path_length
from srah_ompl.planners.registry import PLANNERS
from srah_ompl.base.risk import RiskField
from srah_ompl.worlds.world import World, random_world

__all__ = ["example_seed", "example_paths", "example_map_figure", "continuous_paths",
           "continuous_map_figure", "draw_map"]

_RISK_CMAP = LinearSegmentedColormap.from_list("risk", ["#ffffff", RISK_COLOUR])
_HALO = [patheffects.Stroke(linewidth=4.0, foreground="#222222"), patheffects.Normal()]
_STYLES = {BFS: "-", SRAH: "--", f"{RRTSTAR}-risk": "--", f"{RRTSTAR}-length": "-"}


def example_paths(world: World) -> dict[str, np.ndarray | None]:
    """The grid BFS and SRAH (weighted A*, w = 1.2, cost 1 + phi) paths as (row, col) cells."""
    b = grid.bfs(world.blocked, world.start_cell, world.goal_cell)
    a = grid.astar(world.blocked, world.start_cell, world.goal_cell,
                   weight=PLANNERS[SRAH].defaults["weight"], phi=grid.phi(world.blocked))
    return {BFS: b.cells, SRAH: a.cells}


def example_seed(size: int = 12, density: float = 0.2, max_seed: int = 10_000) -> int:
    """The first seed from 0 on whose ``random_world(size, density, seed)`` both BFS and SRAH
    find a path and the two paths differ."""
    for seed in range(max_seed):
        paths = example_paths(random_world(size, density, seed))
        b, a = paths[BFS], paths[SRAH]
        if b is not None and a is not None and (len(a) != len(b) or not np.array_equal(a, b)):
            return seed
    raise ValueError(f"no seed below {max_seed} gives different BFS and SRAH paths")


def cells_to_xy(cells: np.ndarray) -> np.ndarray:
    """Cell centres (x, y) = (col + 0.5, row + 0.5) of (row, col) cells."""
    cells = np.asarray(cells, dtype=float)
    return np.column_stack([cells[:, 1] + 0.5, cells[:, 0] + 0.5])


def draw_map(ax, blocked: np.ndarray, phi: np.ndarray | None = None, *, colorbar_fig=None,
             gid_prefix: str = "", static_colour: str = STATIC_GREY):
    """Draw free cells white, phi > 0 in orange by value and blocked cells grey; axes in
    cells, origin at the bottom left. The images get gids ``{gid_prefix}map-phi`` and
    ``{gid_prefix}map-blocked``."""
    h, w = blocked.shape
    extent = (0, w, 0, h)
    if phi is not None:
        vmax = max(float(phi.max()), 1e-9)
        im = ax.imshow(np.ma.masked_where(blocked, phi), origin="lower", extent=extent,
                       cmap=_RISK_CMAP, vmin=0, vmax=vmax, interpolation="nearest")
        im.set_gid(f"{gid_prefix}map-phi")
        if colorbar_fig is not None:
            cb = colorbar_fig.colorbar(im, ax=ax, shrink=0.7, pad=0.02)
            cb.set_label("\u03c6 (risk penalty of the cell)")
            cb.set_ticks(sorted({0.0, *np.unique(phi[phi > 0]).tolist()}))
    else:
        ax.imshow(np.zeros((h, w)), origin="lower", extent=extent, cmap=ListedColormap(["white"]),
                  interpolation="nearest")
    im = ax.imshow(np.ma.masked_where(~blocked, blocked.astype(float)), origin="lower",
                   extent=extent, cmap=ListedColormap([static_colour]), vmin=0, vmax=1,
                   interpolation="nearest")
    im.set_gid(f"{gid_prefix}map-blocked")
    ax.set_xticks(np.arange(0, w + 1, 2))
    ax.set_yticks(np.arange(0, h + 1, 2))
    ax.set_xticks(np.arange(0, w + 1), minor=True)
    ax.set_yticks(np.arange(0, h + 1), minor=True)
    ax.grid(which="minor", color="#d0d0d0", lw=0.4)
    ax.tick_params(which="minor", length=0)
    ax.set_xlim(0, w)
    ax.set_ylim(0, h)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cells)")
    ax.set_ylabel("y (cells)")


def _draw_path(ax, label: str, xy: np.ndarray, text: str):
    (line,) = ax.plot(xy[:, 0], xy[:, 1], _STYLES.get(label, "-"), color=planner_colour(label),
                      lw=2.2, label=text, path_effects=_HALO, zorder=4, solid_capstyle="round")
    line.set_gid(f"map-path:{label}")
    return line


def _ends(ax, world: World) -> list[Line2D]:
    (s,) = ax.plot(*world.start_raster, "o", color="black", ms=8,
                   mfc="white", mew=1.6, zorder=5, label="start")
    (g,) = ax.plot(*world.goal_raster, "*", color="black", ms=12,
                   zorder=5, label="goal")
    return [s, g]


@styled
def example_map_figure(size: int = 12, density: float = 0.2, seed: int | None = None):
    """The paper's Fig. 4: a ``size`` x ``size`` random map, phi > 0 in orange by value, and
    the BFS and SRAH paths (``seed`` defaults to :func:`example_seed`)."""
    seed = example_seed(size, density) if seed is None else seed
    world = random_world(size, density, seed)
    phi = grid.phi(world.blocked)
    paths = example_paths(world)
    fig, ax = new_figure(5.6, 5.6)
    draw_map(ax, world.blocked, phi, colorbar_fig=fig)
    handles = []
    summary = []
    for label in (BFS, SRAH):
        cells = paths[label]
        if cells is None:
            continue
        risk = float(sum(phi[r, c] for r, c in cells[1:]))
        moves = len(cells) - 1
        name = "BFS" if label == BFS else "SRAH (w = 1.2)"
        handles.append(_draw_path(ax, label, cells_to_xy(cells),
                                  f"{name}: {moves} moves, \u03a3\u03c6 = {risk:.1f}"))
        summary.append(f"{name} {moves} moves")
    handles += _ends(ax, world)
    fig.suptitle(f"{size} \u00d7 {size} example: random_world(seed = {seed}, \u03c1 = {density:g}),\n"
                 "the first seed where the BFS and SRAH paths differ\n"
                 "\u03a3\u03c6 = sum of \u03c6 over the cells each path enters", fontsize=9)
    bottom_legend(fig, handles, ncol=2)
    return fig


def continuous_paths(world: World, budget=None, plan_seed: int = 0,
                     planner: str = RRTSTAR) -> dict[str, np.ndarray | None]:
    """OMPL ``planner`` paths (x, y) from the start to the goal centre under the risk and the
    length objectives, as labels ``{planner}-risk`` and ``{planner}-length``."""
    from srah_ompl.planners.ompl.planners import (
        plan_points,  # OMPL loads only to draw this
    )

    start, goal = world.start_raster, world.goal_raster
    out = {}
    for objective in ("risk", "length"):
        points, _, _ = plan_points(world.blocked, start, goal, planner=planner,
                                   objective=objective, budget=budget, seed=plan_seed)
        out[f"{planner}-{objective}"] = points
    return out


def _continuous_costs(blocked: np.ndarray, xy: np.ndarray) -> tuple[float, float]:
    return path_length(xy), RiskField(blocked).path_cost(xy)


@styled
def continuous_map_figure(size: int = 12, density: float = 0.2, seed: int | None = None,
                          paths: Mapping[str, np.ndarray | None] | None = None,
                          budget=None, plan_seed: int = 0):
    """The example map in continuous space with OMPL's RRT* under the risk objective
    (J = integral of 1 + phi) and under path length. ``paths`` (label -> (k, 2) array of
    (x, y)) replaces planning, e.g. when OMPL is unavailable."""
    seed = example_seed(size, density) if seed is None else seed
    world = random_world(size, density, seed)
    phi = grid.phi(world.blocked)
    if paths is None:
        paths = continuous_paths(world, budget=budget, plan_seed=plan_seed)
    fig, ax = new_figure(5.6, 5.6)
    draw_map(ax, world.blocked, phi, colorbar_fig=fig)
    handles = []
    for label, xy in paths.items():
        if xy is None:
            continue
        xy = np.asarray(xy, dtype=float)
        length, cost = _continuous_costs(world.blocked, xy)
        text = f"{label}: length {length:.1f}" + ("" if cost is None else f", J = {cost:.1f}")
        handles.append(_draw_path(ax, label, xy, text))
    handles += _ends(ax, world)
    from_budget = "default iteration budget" if budget is None else f"budget {budget}"
    fig.suptitle(f"The same map in continuous space (seed {seed}): RRT* paths,\n"
                 f"one OMPL run each ({from_budget}, planner seed {plan_seed});\n"
                 "J = \u222b(1 + \u03c6) ds along the path, exact over the cells", fontsize=9)
    bottom_legend(fig, handles, ncol=2)
    return fig
