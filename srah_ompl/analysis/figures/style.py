"""One look for every figure: the Okabe-Ito palette, a fixed colour per planner, saving.

The palette is Okabe and Ito's eight colours ("Color Universal Design", 2008), which stay
distinguishable under the common forms of colour-vision deficiency. Each planner label has
one colour in every figure: the labels the project ships have fixed colours
(:data:`PLANNER_COLOURS`); any other label gets one of the remaining palette colours, chosen
by a stable hash of the label, so it too is the same in every figure and on every run.

Orange shows risk on maps (cells with phi > 0, as in the paper's Fig. 4) and black marks
the paper's reported values; the two planners that also use them (Informed RRT*, BIT*) are
never drawn on a map nor beside the paper's values.
"""

from __future__ import annotations

import functools
import zlib
from collections.abc import Iterable
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from srah_ompl.analysis.paper import BFS, GREEDY, GREEDY_WALK, RRTSTAR, SRAH  # noqa: E402
from srah_ompl.base.files import make_folder, replacing  # noqa: E402

__all__ = [
    "OKABE_ITO", "PLANNER_COLOURS", "RISK_COLOUR", "PAPER_COLOUR", "STATIC_GREY",
    "planner_colour", "distinct_colours", "new_figure", "styled", "save_figure", "DPI", "bottom_legend",
]

#: Okabe-Ito, in their published order.
OKABE_ITO: dict[str, str] = {
    "black": "#000000",
    "orange": "#E69F00",
    "sky blue": "#56B4E9",
    "bluish green": "#009E73",
    "yellow": "#F0E442",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "reddish purple": "#CC79A7",
}

#: Fixed planner colours. The grid planners of the paper and the continuous planners of
#: ``continuous-vs-grid`` each get distinct colours; the two sets share colours only where
#: they are not run together (greedy readings vs FMT* and PRM*).
PLANNER_COLOURS: dict[str, str] = {
    BFS: OKABE_ITO["blue"],
    SRAH: OKABE_ITO["bluish green"],
    GREEDY: OKABE_ITO["reddish purple"],
    GREEDY_WALK: OKABE_ITO["vermillion"],
    f"{RRTSTAR}-risk": OKABE_ITO["sky blue"],
    f"{RRTSTAR}-length": OKABE_ITO["yellow"],
    "informed_rrtstar-risk": OKABE_ITO["orange"],
    "bitstar-risk": OKABE_ITO["black"],
    "fmt-risk": OKABE_ITO["reddish purple"],
    "prmstar-risk": OKABE_ITO["vermillion"],
}

RISK_COLOUR = OKABE_ITO["orange"]
PAPER_COLOUR = OKABE_ITO["black"]
#: Static obstacles: a neutral grey, outside the palette on purpose.
STATIC_GREY = "#5a5a5a"

#: Colours for labels without a fixed one: those of the palette no grid planner uses first
#: (so an unknown label is told apart from the paper's planners), then the rest.
_GRID_USED = {PLANNER_COLOURS[k] for k in (BFS, SRAH, GREEDY, GREEDY_WALK)}
_FALLBACK = ([c for c in OKABE_ITO.values() if c not in _GRID_USED]
             + [c for c in OKABE_ITO.values() if c in _GRID_USED])

DPI = 150

_RC = {
    "font.size": 9,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "svg.hashsalt": "srah",  # stable ids in the SVG output
    "svg.fonttype": "none",
}


def planner_colour(label: str) -> str:
    """The colour of a planner label: fixed for known labels, a stable choice otherwise.

    Examples
    --------
    >>> planner_colour("srah")
    '#009E73'
    >>> planner_colour("my-planner") == planner_colour("my-planner")
    True
    """
    if label in PLANNER_COLOURS:
        return PLANNER_COLOURS[label]
    return _FALLBACK[zlib.crc32(label.encode("utf-8")) % len(_FALLBACK)]


#: Beyond Okabe-Ito's eight, for figures with more planners: Paul Tol's "muted" colours that
#: differ from the palette (P. Tol, "Colour schemes", SRON/EPS/TN/09-002).
EXTRA_COLOURS = ("#882255", "#44AA99", "#999933", "#332288", "#AA4499", "#DDCC77", "#88CCEE",
                 "#117733")


def distinct_colours(labels) -> dict[str, str]:
    """A colour per label, no two alike within one figure: each label keeps its usual
    :func:`planner_colour` unless an earlier label of the figure took it, and then gets the
    first colour nobody in the figure uses (Okabe-Ito, then :data:`EXTRA_COLOURS`).

    >>> c = distinct_colours(["greedy", "fmt-risk", "srah"])
    >>> len(set(c.values())) == 3 and c["greedy"] == planner_colour("greedy")
    True
    """
    labels = list(dict.fromkeys(labels))
    out: dict[str, str] = {}
    for label in labels:  # fixed colours first, in order
        c = planner_colour(label)
        if label in PLANNER_COLOURS and c not in out.values():
            out[label] = c
    for label in labels:
        if label in out:
            continue
        c = planner_colour(label)
        if c in out.values():
            spare = [x for x in (*OKABE_ITO.values(), *EXTRA_COLOURS)
                     if x not in out.values() and x != RISK_COLOUR]
            c = spare[0] if spare else c
        out[label] = c
    return {lb: out[lb] for lb in labels}


def styled(func):
    """Run a figure function under the project's rcParams (fonts are fixed at artist creation)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with matplotlib.rc_context(_RC):
            return func(*args, **kwargs)

    return wrapper


def new_figure(width: float = 6.4, height: float = 4.0, **subplot_kw) -> tuple[Figure, object]:
    """A Figure on the Agg canvas (no pyplot, no global state) and its axes.

    ``subplot_kw`` goes to :meth:`Figure.subplots` (``nrows``, ``ncols``, ``sharey``...).
    """
    with matplotlib.rc_context(_RC):
        fig = Figure(figsize=(width, height), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(**subplot_kw)
    return fig, axes


def bottom_legend(fig: Figure, handles, labels=None, ncol: int | None = None) -> None:
    """A legend below the axes, outside the plotting area, so it never covers data."""
    if labels is None:
        labels = [h.get_label() for h in handles]
    fig.legend(handles, labels, loc="outside lower center", ncol=ncol or min(len(handles), 4),
               frameon=False, fontsize=_RC["legend.fontsize"])


def save_figure(fig: Figure, out_dir: str | Path, stem: str,
                formats: Iterable[str] = ("png", "svg")) -> list[Path]:
    """Save ``fig`` as ``out_dir/stem.png`` (150 dpi) and ``out_dir/stem.svg``; return paths."""
    out_dir = Path(out_dir)
    make_folder(out_dir)
    paths = []
    with matplotlib.rc_context(_RC):
        for fmt in formats:
            path = out_dir / f"{stem}.{fmt}"
            with replacing(path) as f:
                fig.savefig(f, dpi=DPI, format=fmt,
                            metadata={"Date": None} if fmt == "svg" else None)
            paths.append(path)
    return paths
