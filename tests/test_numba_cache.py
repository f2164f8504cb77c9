"""An installed package keeps numba's cache out of site-packages, so a later editable install
is not shadowed by leftover ``__pycache__`` folders (see ``grid/_numba_cache.py``)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from grid._numba_cache import cache_dir_for, user_cache_dir

ROOT = Path(__file__).resolve().parents[1]


def _venv_with_installed_grid(tmp: Path) -> tuple[Path, Path]:
    """A venv whose site-packages holds a copy of ``grid`` (as ``pip install .`` puts it),
    with this interpreter's packages (numpy, numba) reachable through a .pth file."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(tmp / "venv")],
                   check=True, timeout=120)
    python = tmp / "venv" / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    site_dir = Path(subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True, capture_output=True, text=True, timeout=60).stdout.strip())
    shutil.copytree(ROOT / "grid", site_dir / "grid", ignore=shutil.ignore_patterns("__pycache__"))
    (site_dir / "deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    return python, site_dir


def test_installed_kernels_cache_in_the_user_cache_folder_not_in_site_packages(tmp_path):
    python, site_dir = _venv_with_installed_grid(tmp_path)
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    code = ("import numpy as np, grid; "
            "print(grid.__file__, grid.bfs(np.zeros((3, 3), bool), (0, 0), (2, 2)).cost)")
    out = subprocess.run([str(python), "-c", code], capture_output=True, text=True,
                         timeout=600, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == [str(site_dir / "grid" / "__init__.py"), "4.0"]
    assert list((site_dir / "grid").rglob("*.nbi")) == []
    assert list((tmp_path / "cache" / "srah-ompl" / "numba").rglob("*.nbi")) != []


def test_a_source_tree_and_a_chosen_cache_folder_keep_numbas_default():
    site_dirs = [sysconfig.get_paths()["purelib"]]
    assert cache_dir_for(ROOT, site_dirs, {}) is None
    installed = Path(site_dirs[0])
    assert cache_dir_for(installed, site_dirs, {"NUMBA_CACHE_DIR": "/x"}) is None
    assert cache_dir_for(installed, site_dirs, {"XDG_CACHE_HOME": "/x"}) == user_cache_dir(
        {"XDG_CACHE_HOME": "/x"})


def test_the_user_cache_folder_follows_each_platforms_convention():
    assert user_cache_dir({"LOCALAPPDATA": "C:/L"}, "win32") == Path("C:/L/srah-ompl/numba")
    assert user_cache_dir({}, "darwin") == Path.home() / "Library/Caches/srah-ompl/numba"
    assert user_cache_dir({}, "linux") == Path.home() / ".cache/srah-ompl/numba"
