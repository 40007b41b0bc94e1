"""File output: atomic writes into regular files only, and output folders (a leaf: imports only errors).

Every file manip writes goes through :func:`write_atomic`: the bytes go to a temporary file beside
the target, then one rename puts them in place, so a reader never sees half a file and an error (or
a signal the command line turns into an exit) leaves the old file as it was and no temporary behind.
Only regular files are replaced: a directory, a device (``/dev/null``), a FIFO or a socket is refused,
``--force`` or not.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

from ..errors import FileError

MAX_NAME_BYTES = 255  # the longest file name most file systems take


_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISSOCK, "a socket"),
)


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def check_target(path: str | os.PathLike, force: bool = False) -> Path:
    """The path, checked as a file to write: a new name in an existing folder, or (with ``force``) an
    existing regular file. Raises ManipError saying what the path is otherwise."""
    text = os.fspath(path)
    if not text or text.endswith(("/", os.sep)):
        raise FileError(f"{text or repr(text)}: names a folder (ends with '/'); give a file name")
    p = Path(text)
    if len(os.fsencode(p.name)) > MAX_NAME_BYTES:
        raise FileError(f"{p.name[:40]}...: the file name is longer than {MAX_NAME_BYTES} bytes")
    try:
        st = p.stat()
    except FileNotFoundError:
        st = None
    except OSError as exc:  # e.g. a path below a file (ENOTDIR), a loop of links
        raise FileError(f"{p}: {exc.strerror}") from None
    if st is not None:
        if not stat.S_ISREG(st.st_mode):
            raise FileError(f"{p} is {_kind(st.st_mode)}; manip writes regular files only")
        if not force:
            raise FileError(f"{p} exists; pass --force to overwrite it")
    parent = p.parent
    if not parent.exists():
        raise FileError(f"{p}: folder {parent} does not exist")
    if not parent.is_dir():
        raise FileError(f"{p}: {parent} is not a folder")
    return p


def write_atomic(path: str | os.PathLike, data: str | bytes, force: bool = False) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` through a temporary file and a rename.

    Raises:
        ManipError: ``path`` exists and ``force`` is False; it is not a regular file; its folder does not
            exist; the write fails (read-only folder, full disk, file size limit), each named.
    """
    p = check_target(path, force)
    raw = data.encode() if isinstance(data, str) else bytes(data)
    try:
        fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name[:200]}.", suffix=".tmp")
    except OSError as exc:
        raise FileError(f"cannot write {p}: {exc.strerror} (in {p.parent})") from None
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600 files; give the usual mode
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
        os.replace(tmp, p)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise FileError(f"cannot write {p}: {exc.strerror}") from None
    except BaseException:  # KeyboardInterrupt, or SystemExit from a signal handler
        Path(tmp).unlink(missing_ok=True)
        raise
    return p


def output_dir(path: str | os.PathLike) -> Path:
    """An output folder: created if missing (with its parents); ManipError if it or a parent is a file."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise FileError(f"{p} is {_kind(p.stat().st_mode) if not p.is_file() else 'a file'}, not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:  # a parent is a file (ENOTDIR / EEXIST), or read-only
        raise FileError(f"cannot make the folder {p}: {exc.strerror}") from None
    return p


__all__ = ["write_atomic", "check_target", "output_dir", "MAX_NAME_BYTES"]
