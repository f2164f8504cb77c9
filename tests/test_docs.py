"""The documentation builds without a warning, and the API reference covers every module."""

from __future__ import annotations

import importlib.util
import os
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
DOCS_EXTENSIONS = ("sphinx", "numpydoc", "myst_parser")


def _missing_extensions() -> list[str]:
    return [name for name in DOCS_EXTENSIONS if importlib.util.find_spec(name) is None]


def test_sphinx_builds_without_warnings(tmp_path):
    missing = _missing_extensions()
    if missing:
        pytest.skip(f"docs extra not installed ({', '.join(missing)}): pip install -e .[docs]")
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-E", "-b", "html",
           "-d", str(tmp_path / "doctrees"), str(DOCS), str(tmp_path / "html")]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=ROOT, env=env)
    assert done.returncode == 0, f"sphinx-build failed:\n{done.stdout}\n{done.stderr}"
    html = (tmp_path / "html" / "api" / "sim.html").read_text(encoding="utf-8")
    assert "run_trial" in html  # autodoc really imported and documented the package
    assert (tmp_path / "html" / "design.html").is_file()


def _modules() -> list[str]:
    names = []
    for package in ("grid", "srah_ompl"):
        names.append(package)
        for info in pkgutil.walk_packages([str(ROOT / package)], prefix=f"{package}."):
            parts = info.name.split(".")
            if not any(part.startswith("_") for part in parts):
                names.append(info.name)
    return sorted(names)


def test_every_public_module_has_a_place_in_the_api_reference():
    documented = set()
    for page in (DOCS / "api").glob("*.rst"):
        documented |= set(re.findall(r"^\.\. automodule:: (\S+)", page.read_text(), re.M))
    missing = [name for name in _modules() if name not in documented]
    assert not missing, f"modules missing from docs/api/*.rst: {missing}"


def test_design_notes_are_in_the_repository():
    cited = []
    for folder in ("grid", "srah_ompl", "tests", "benchmarks"):
        for path in (ROOT / folder).rglob("*.py"):
            if path == Path(__file__).resolve():
                continue
            text = path.read_text(encoding="utf-8")
            if re.search(r"(?<!docs/)DESIGN\.md", text):
                cited.append(str(path.relative_to(ROOT)))
    assert not cited, f"cite docs/design.md instead of DESIGN.md in {cited}"
    assert (DOCS / "design.md").is_file()
