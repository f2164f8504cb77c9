"""Where numba caches the compiled kernels: a per-user folder when the package is installed.

The kernels are compiled with ``cache=True``. Left alone, numba writes its cache files into a
``__pycache__`` folder beside each source file, which for an installed package is
``site-packages/grid`` and ``site-packages/srah_ompl``. pip does not know those files, so
uninstalling leaves the two folders behind, and a later editable install
(``pip install -e .``) is shadowed by them: ``import srah_ompl`` finds the leftover folder as
an empty namespace package. So, when this package lives in a site-packages folder and the
user has not chosen a cache folder (``NUMBA_CACHE_DIR``), the cache goes to a folder of the
user's cache directory instead (:func:`user_cache_dir`). In a source tree (a clone, an
editable install) numba's default is kept. This runs once, at the first import of ``grid``,
before any kernel is decorated; ``NUMBA_CACHE_DIR`` applies to every numba user of the
process, as numba's own setting does.
"""

from __future__ import annotations

import os
import site
import sys
import sysconfig
from collections.abc import Iterable, Mapping
from pathlib import Path

__all__ = ["cache_dir_for", "user_cache_dir", "use_user_cache_when_installed"]

_PACKAGE_PARENT = Path(__file__).resolve().parent.parent


def _site_dirs() -> list[str]:
    dirs = [sysconfig.get_paths()[k] for k in ("purelib", "platlib")]
    dirs += getattr(site, "getsitepackages", list)()
    if site.ENABLE_USER_SITE:
        dirs.append(site.getusersitepackages())
    return dirs


def user_cache_dir(env: Mapping[str, str] = os.environ, platform: str = sys.platform) -> Path:
    """The user's cache folder for this package's numba cache.

    ``%LOCALAPPDATA%`` on Windows, ``~/Library/Caches`` on macOS, ``$XDG_CACHE_HOME`` or
    ``~/.cache`` elsewhere, each followed by ``srah-ompl/numba``.

    Examples
    --------
    >>> user_cache_dir({"XDG_CACHE_HOME": "/c"}, "linux").as_posix()
    '/c/srah-ompl/numba'
    """
    if platform == "win32" and env.get("LOCALAPPDATA"):
        base = Path(env["LOCALAPPDATA"])
    elif platform == "darwin":
        base = Path.home() / "Library" / "Caches"
    else:
        base = Path(env["XDG_CACHE_HOME"]) if env.get("XDG_CACHE_HOME") else Path.home() / ".cache"
    return base / "srah-ompl" / "numba"


def cache_dir_for(package_parent: Path, site_dirs: Iterable[str],
                  env: Mapping[str, str]) -> Path | None:
    """The folder numba should cache into, or None to keep numba's default.

    Examples
    --------
    >>> env = {"XDG_CACHE_HOME": "/c"}
    >>> cache_dir_for(Path("/v/site-packages"), ["/v/site-packages"], env).as_posix()
    '/c/srah-ompl/numba'
    >>> cache_dir_for(Path("/home/me/srah-ompl"), ["/v/site-packages"], env) is None
    True
    >>> cache_dir_for(Path("/v/site-packages"), ["/v/site-packages"],
    ...               {"NUMBA_CACHE_DIR": "/mine"}) is None
    True
    """
    if env.get("NUMBA_CACHE_DIR"):
        return None
    installed = {Path(d).resolve() for d in site_dirs if d}
    return user_cache_dir(env) if Path(package_parent).resolve() in installed else None


def use_user_cache_when_installed() -> None:
    """Set ``NUMBA_CACHE_DIR`` to :func:`user_cache_dir` when the package is installed."""
    folder = cache_dir_for(_PACKAGE_PARENT, _site_dirs(), os.environ)
    if folder is None:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:  # no writable home: numba's default stays
        return
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    config = sys.modules.get("numba.core.config")
    if config is not None:  # numba imported before us: let it read the variable again
        config.reload_config()
