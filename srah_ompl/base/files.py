"""Reading input files and writing results without following what a folder holds.

Reading: :func:`read_regular` opens without blocking (a FIFO cannot hang the open), refuses
whatever ``fstat`` says is not a regular file (a device such as ``/dev/zero``, a FIFO, a
socket, a folder) and a file larger than its bound, and never reads more than the bound.

Writing inside a results folder: :func:`replacing` writes a temporary file in the target's
folder (created with ``O_EXCL``, which never follows a link) and renames it over the target,
so a symbolic link there is replaced, never followed, and no reader sees a half-written file.
Files opened in place (the lock, the database) go through :func:`open_nofollow` or
:func:`refuse_link`, which refuse a symbolic link as the final component;
:func:`make_folder` refuses a folder inside the results folder that is a link. The results
folder itself is the user's choice and may be a link.

Every refusal is an OSError whose ``filename`` is the path and whose ``strerror`` says what
is wrong, so the command line prints it as ``PATH: reason`` in one line.

Examples
--------
>>> import tempfile, os
>>> d = tempfile.mkdtemp()
>>> with replacing(os.path.join(d, "a.txt")) as f:
...     _ = f.write(b"hello")
>>> read_regular(os.path.join(d, "a.txt"), 100)
b'hello'
>>> read_regular(d, 100)
Traceback (most recent call last):
...
IsADirectoryError: [Errno 21] not a regular file (a folder): '...'
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

__all__ = ["read_regular", "read_text", "open_nofollow", "refuse_link", "replacing",
           "replacing_path", "write_replacing", "make_folder"]

_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a device"),
          (stat.S_ISBLK, "a device"), (stat.S_ISSOCK, "a socket"))


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a file")


def _refused(path: str | Path, code: int, reason: str) -> OSError:
    return OSError(code, reason, str(path))


def _check_regular(fd: int, path: str | Path, limit: int | None) -> os.stat_result:
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        code = errno.EISDIR if stat.S_ISDIR(st.st_mode) else errno.EINVAL
        raise _refused(path, code, f"not a regular file ({_kind(st.st_mode)})")
    if limit is not None and st.st_size > limit:
        raise _refused(path, errno.EFBIG, f"the file is {st.st_size:,} bytes, too large: "
                                          f"at most {limit:,}")
    return st


def read_regular(path: str | Path, limit: int) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them.

    Raises
    ------
    OSError
        When the file cannot be opened, is not a regular file (``strerror`` names its kind)
        or is larger than ``limit`` bytes.
    """
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    try:
        size = _check_regular(fd, path, limit).st_size
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as f:
            data = f.read(size + 1)  # never a buffer larger than the file
    finally:
        os.close(fd)
    if len(data) > size:
        raise _refused(path, errno.EAGAIN, "the file grew while it was read")
    return data


def read_text(path: str | Path, limit: int, encoding: str = "utf-8") -> str:
    """:func:`read_regular`, decoded (UnicodeDecodeError when it does not decode)."""
    return read_regular(path, limit).decode(encoding)


def open_nofollow(path: str | Path, flags: int, mode: int = 0o644) -> int:
    """``os.open`` that refuses a symbolic link or a file that is not regular at ``path``.

    Opening never blocks on a FIFO; the descriptor returned is in blocking mode.
    """
    try:
        fd = os.open(path, flags | os.O_NOFOLLOW | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0),
                     mode)
    except OSError as exc:
        if exc.errno == errno.ELOOP or (exc.errno == errno.ENXIO and _is_fifo(path)):
            refuse_link(path)
            raise _refused(path, errno.EINVAL, "not a regular file (a FIFO)") from None
        raise
    try:
        _check_regular(fd, path, None)
        os.set_blocking(fd, True)
    except BaseException:
        os.close(fd)
        raise
    return fd


def _is_fifo(path: str | Path) -> bool:
    try:
        return stat.S_ISFIFO(os.lstat(path).st_mode)
    except OSError:
        return False


def refuse_link(path: str | Path) -> None:
    """Raise OSError naming ``path`` when it is a symbolic link (dangling or not), or exists
    and is not a regular file."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    if stat.S_ISLNK(st.st_mode):
        raise _refused(path, errno.ELOOP, "is a symbolic link, which is never followed "
                                          "inside a results folder; remove it")
    if not stat.S_ISREG(st.st_mode):
        code = errno.EISDIR if stat.S_ISDIR(st.st_mode) else errno.EINVAL
        raise _refused(path, code, f"not a regular file ({_kind(st.st_mode)}); remove it")


def make_folder(path: str | Path) -> Path:
    """Create the folder ``path`` (and its parents) and refuse it when it is a symbolic
    link or not a folder."""
    path = Path(path)
    if path.is_symlink():
        raise _refused(path, errno.ELOOP, "is a symbolic link, which is never followed "
                                          "inside a results folder; remove it")
    path.mkdir(parents=True, exist_ok=True)
    if path.is_symlink() or not path.is_dir():
        raise _refused(path, errno.ENOTDIR, "is not a folder")
    return path


@contextlib.contextmanager
def replacing_path(path: str | Path) -> Iterator[Path]:
    """The name of a new, empty temporary file next to ``path`` (same suffix), for writers
    that want a file name; on success it replaces ``path`` (a link there is replaced, not
    followed); on an error it is removed and ``path`` is untouched."""
    path = Path(path)
    if path.is_dir() and not path.is_symlink():
        raise _refused(path, errno.EISDIR, "is a folder; give a file name")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix or ".tmp",
                               dir=path.parent)
    try:
        os.fchmod(fd, 0o644)
        os.close(fd)
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def replacing(path: str | Path) -> Iterator[BinaryIO]:
    """A binary file to write; on success it replaces ``path`` (a link there is replaced,
    not followed); on an error the temporary file is removed and ``path`` is untouched."""
    with replacing_path(path) as tmp, open(tmp, "wb") as f:
        yield f


def write_replacing(path: str | Path, data: str | bytes, encoding: str = "utf-8") -> None:
    """Write ``data`` to ``path`` through :func:`replacing`."""
    with replacing(path) as f:
        f.write(data.encode(encoding) if isinstance(data, str) else data)
