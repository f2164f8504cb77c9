"""One run at a time per results folder: ``DIR/.lock``, naming the process that holds it.

The lock is an ``flock`` on ``DIR/.lock``, which the kernel drops when the holder ends,
however it ends: a lock file left by a killed run is taken over by the next one. The file
holds ``pid``, ``host`` and start time of the holder, for the message a second run prints.
Where ``flock`` is unavailable (some network file systems) the file's pid decides: a lock
whose pid is not alive on this host is stale and taken over.
"""

from __future__ import annotations

import errno
import json
import os
import socket
import time
from pathlib import Path

from srah_ompl.base.files import open_nofollow, read_regular

try:
    import fcntl
except ImportError:  # not POSIX: the pid in the file decides
    fcntl = None

__all__ = ["FolderLock", "FolderBusy"]

LOCK_NAME = ".lock"


class FolderBusy(Exception):
    """Another run is writing the results folder."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _describe(info: dict) -> str:
    if not info:
        return "a process that has not written its name yet"
    since = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(info.get("since", 0)))
    return f"pid {info.get('pid')} on host {info.get('host')}, since {since}"


class FolderLock:
    """Exclusive right to write ``folder``; a context manager. Raises FolderBusy."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.path = self.folder / LOCK_NAME
        self._fd: int | None = None

    def holder(self) -> dict:
        """What the lock file says about its holder (empty when unreadable)."""
        try:
            return json.loads(read_regular(self.path, 4096).decode("utf-8"))
        except (OSError, ValueError):
            return {}

    def acquire(self) -> "FolderLock":
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OSError(exc.errno, f"cannot create the results folder: "
                                     f"{exc.strerror or exc}", str(self.folder)) from None
        while True:
            fd = open_nofollow(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                if not self._lock(fd):
                    raise FolderBusy(
                        f"{self.folder} is being written by another run ({_describe(self.holder())}); "
                        "wait for it to finish, or use another --out")
                try:  # the holder before us may have removed the file we opened
                    if os.fstat(fd).st_ino == os.stat(self.path).st_ino:
                        break
                except FileNotFoundError:
                    pass
            except BaseException:
                os.close(fd)
                raise
            os.close(fd)
        info = {"pid": os.getpid(), "host": socket.gethostname(), "since": time.time()}
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps(info).encode())
        os.fsync(fd)
        self._fd = fd
        return self

    def _lock(self, fd: int) -> bool:
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                return True
            except BlockingIOError:
                return False
            except OSError as exc:
                if exc.errno not in (errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL):
                    raise
        info = self.holder()
        pid, host = info.get("pid"), info.get("host")
        if not isinstance(pid, int) or pid == os.getpid():
            return True
        if host != socket.gethostname():
            return False  # whether a process on another machine is alive is unknown here
        return not _alive(pid)

    def release(self) -> None:
        if self._fd is None:
            return
        try:
            self.path.unlink()
        except FileNotFoundError:
            pass
        os.close(self._fd)  # drops the flock
        self._fd = None

    def __enter__(self) -> "FolderLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()
