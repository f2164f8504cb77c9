"""The package's layers: every import goes down the layer order, and no import forms a cycle.

Layers, bottom first: ``grid`` (depends on nothing of ours), ``srah_ompl.base``,
``srah_ompl.worlds``, ``srah_ompl.sim``, ``srah_ompl.planners``, ``srah_ompl.experiments``,
``srah_ompl.analysis``, then the top modules (``api``, ``cli``, ``progress``, ``__main__``,
``__init__``, and ``ros``, the ROS 2 node beside the command line). Only ``srah_ompl.planners.ompl`` may import ``ompl``. Imports inside functions
count too (a deliberately lazy import still has to go down), and so do imports hidden in
strings: an ``importlib.import_module("...")`` or ``__import__("...")`` call and a
``"module:attribute"`` string (an entry-point style reference) name a module of ours that
must be in the same layer or below.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
LAYERS = ["grid", "srah_ompl.base", "srah_ompl.worlds", "srah_ompl.sim", "srah_ompl.planners",
          "srah_ompl.experiments", "srah_ompl.analysis", "srah_ompl"]


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _layer(module: str) -> int:
    """Index of the layer whose name is the longest prefix of ``module``."""
    matches = [layer for layer in LAYERS if module == layer or module.startswith(layer + ".")]
    return LAYERS.index(max(matches, key=len)) if matches else -1


def _is_module(name: str) -> bool:
    path = ROOT / name.replace(".", "/")
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


#: A "module:attribute" reference to a module of ours (or of ompl).
_REFERENCE = re.compile(r"((?:grid|srah_ompl|ompl)(?:\.[A-Za-z_]\w*)*):[A-Za-z_][\w.]*")
_IMPORT_CALLS = ("import_module", "__import__")


def _string_imports(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, module) of every module named by an import call or a "module:attr" string."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and node.args:
            fn = node.func
            name = fn.attr if isinstance(fn, ast.Attribute) else getattr(fn, "id", "")
            arg = node.args[0]
            if name in _IMPORT_CALLS and isinstance(arg, ast.Constant) \
                    and isinstance(arg.value, str) and not arg.value.startswith("."):
                out.append((node.lineno, arg.value))
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            match = _REFERENCE.fullmatch(node.value.strip())
            if match:
                out.append((node.lineno, match.group(1)))
    return out


def _imports(module: str, source: str, *, top_only: bool = False) -> list[tuple[int, str]]:
    """(line, module) of every import of ours, or of ompl, in a module's source (with
    ``top_only``, the import statements at module level alone: what runs at import)."""
    tree = ast.parse(source)
    is_package = _is_module(module) and (ROOT / module.replace(".", "/") / "__init__.py").is_file()
    package = module if is_package else module.rpartition(".")[0]
    out = []
    for node in (tree.body if top_only else ast.walk(tree)):
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([base] if base else []))
            out.append((node.lineno, base))
            # `from srah_ompl.base import raster` imports the submodule srah_ompl.base.raster
            out += [(node.lineno, f"{base}.{a.name}") for a in node.names
                    if _is_module(f"{base}.{a.name}")]
    if not top_only:
        out += _string_imports(tree)
    return [(line, m) for line, m in out if m.split(".")[0] in ("grid", "srah_ompl", "ompl")]


def _sources() -> dict[str, str]:
    return {_module_name(p): p.read_text(encoding="utf-8")
            for pkg in ("grid", "srah_ompl") for p in sorted((ROOT / pkg).rglob("*.py"))}


def _violations(sources: dict[str, str]) -> list[str]:
    bad = []
    for here, source in sources.items():
        for line, target in _imports(here, source):
            where = f"{here}:{line}"
            if target.split(".")[0] == "ompl":
                if not here.startswith("srah_ompl.planners.ompl"):
                    bad.append(f"{where}: imports ompl outside srah_ompl.planners.ompl")
            elif _layer(target) > _layer(here):
                bad.append(f"{where}: {here} imports {target}, a layer above it")
    return bad


def _cycles(sources: dict[str, str]) -> list[list[str]]:
    """Cycles among module-level imports of our modules (Tarjan's strongly connected sets)."""
    # A submodule's import of its own package (``from grid import _kernels`` runs grid's
    # __init__) is how packages work, not a cycle.
    graph = {here: {m for _, m in _imports(here, source, top_only=True)
                    if m in sources and m != here and not here.startswith(m + ".")}
             for here, source in sources.items()}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_every_import_goes_down_the_layers():
    assert _violations(_sources()) == []


def test_no_module_level_import_cycle():
    assert _cycles(_sources()) == []


def test_grid_depends_on_nothing_of_ours():
    grid_sources = {m: s for m, s in _sources().items() if _layer(m) == 0}
    assert grid_sources
    for module, source in grid_sources.items():
        assert all(m.split(".")[0] == "grid" for _, m in _imports(module, source)), module


@pytest.mark.parametrize("source, expect", [
    ("from srah_ompl.analysis.stats import wilson_interval\n", "a layer above it"),
    ("from ompl import base as ob\n", "imports ompl outside"),
    ("def f():\n    from srah_ompl.cli import main\n", "a layer above it"),
    ("from ..experiments import store\n", "a layer above it"),
    ('CLASSES = {"ompl": "srah_ompl.planners.ompl.planners:OmplPlanner"}\n',
     "a layer above it"),
    ('import importlib\nm = importlib.import_module("srah_ompl.experiments.store")\n',
     "a layer above it"),
    ('def f():\n    return __import__("srah_ompl.cli")\n', "a layer above it"),
    ('from importlib import import_module\nimport_module("ompl.base")\n',
     "imports ompl outside"),
])
def test_the_check_catches_an_upward_import(source, expect):
    bad = _violations({"srah_ompl.base.probe": source})
    assert bad and all(expect in b for b in bad)


@pytest.mark.parametrize("source", [
    'NOTE = "see srah_ompl.planners.registry"\n',  # prose, not a reference
    'REF = "srah_ompl.base.geometry:cell_of"\n',  # a reference within the layer
    'import importlib\nimportlib.import_module(".raster", "srah_ompl.base")\n',
])
def test_the_check_lets_string_references_that_go_down_pass(source):
    assert _violations({"srah_ompl.base.probe": source}) == []


def test_the_check_catches_a_cycle():
    sources = {**_sources(),
               "srah_ompl.base.geometry": "from srah_ompl.base.raster import flatten\n"}
    assert ["srah_ompl.base.geometry", "srah_ompl.base.raster"] in _cycles(sources)
