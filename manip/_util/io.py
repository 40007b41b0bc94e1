"""File input and output: regular files only, read bounded and written atomically, output folders,
safe output names and sets of outputs written whole or not at all (a leaf: imports only errors).

Every file manip reads that a user names (a DH table, a URDF, an SRDF, a scene file, joint samples, a
reachability map) goes through :func:`open_input` / :func:`read_input`: the path is checked before it
is opened (a regular file, not a FIFO, a device, a folder or a dangling link: refused, named, with the
kind of input), opened without blocking and checked again on the open file (no race with a swap), and
read up to a bound per kind of input. A path is first checked by :func:`check_path` (no empty path, no
NUL, no name longer than NAME_MAX bytes, no path longer than PATH_MAX), which the outputs share.

Every file manip writes goes through :func:`write_atomic`: the bytes go to a temporary file beside
the target, then one rename puts them in place, so a reader never sees half a file and an error (or
a signal the command line turns into an exit) leaves the old file as it was and no temporary behind.
Only regular files are replaced: a directory, a device (``/dev/null``), a FIFO or a socket is refused,
``--force`` or not.

A file name made from input text (a robot's name, from a URDF or a DH table) goes through
:func:`safe_name` and :func:`output_path`: one plain file name, inside the output folder. A command
that writes several files writes them as an :class:`OutputSet`: into a hidden temporary folder inside
the output folder, moved into place together at the end, so an error or a signal leaves either the
whole set or nothing new (and no temporary folder). The command line's SIGTERM / SIGHUP handler is
:func:`on_signal`: it raises :class:`Terminated` once, and waits while a set is being moved into place.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import shutil
import stat
import tempfile
import unicodedata
from pathlib import Path
from typing import IO

import numpy as np

from ..errors import FileError

MAX_NAME_BYTES = 255  # the longest file name most file systems take (NAME_MAX)
MAX_PATH_BYTES = 4095  # the longest path Linux takes (PATH_MAX, its terminating NUL apart)
MAX_STEM = 100  # the longest name safe_name gives (leaves room for suffixes such as _reachability_xz.png)
STAGING_PREFIX = ".manip-partial-"  # the temporary folder of an OutputSet, inside the output folder


_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISSOCK, "a socket"),
)


def _kind(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def _shown(text: str) -> str:
    return text if len(text) <= 80 else text[:60] + "..." + text[-16:]


def check_path(path: str | os.PathLike, what: str = "path") -> str:
    """``path`` as text, checked as a name the system can take: not empty, no NUL byte, each part at
    most :data:`MAX_NAME_BYTES` bytes (NAME_MAX) and the whole at most :data:`MAX_PATH_BYTES` (PATH_MAX).
    ``what`` names it in the error (an option such as ``--out``, or a kind of input).

    Raises:
        FileError: naming ``what`` and the part that is too long (before the system says ENAMETOOLONG).
    """
    if not isinstance(path, (str, bytes, os.PathLike)):
        raise FileError(f"{what} = {type(path).__name__}: expected a path (str or os.PathLike)")
    text = os.fsdecode(os.fspath(path))
    if not text:
        raise FileError(f"{what} = '': expected a path, got an empty one")
    if "\0" in text:
        raise FileError(f"{what} = {_shown(text)!r}: a path cannot hold a NUL byte", path=None)
    raw = os.fsencode(text)
    if len(raw) > MAX_PATH_BYTES:
        raise FileError(f"{what} = {_shown(text)}: the path is longer than {MAX_PATH_BYTES} bytes ({len(raw)} bytes)")
    for part in text.split(os.sep):
        if len(os.fsencode(part)) > MAX_NAME_BYTES:
            raise FileError(
                f"{what} = {_shown(text)}: a name in it ({_shown(part)[:24]}...) is longer than {MAX_NAME_BYTES} bytes "
                f"({len(os.fsencode(part))} bytes; the file system's limit)"
            )
    return text


def check_target(path: str | os.PathLike, force: bool = False, what: str = "", parents: bool = False) -> Path:
    """The path, checked as a file to write: a new name in an existing folder, or (with ``force``) an
    existing regular file. A dangling symbolic link exists (``force`` replaces the link itself); a
    path ending in ``/`` names a folder. ``what``: the option it came from (``--html``), named in the
    error. ``parents``: a missing folder is fine (the caller makes it with :func:`output_dir`) unless
    a file stands where one of its folders would be. Raises ManipError saying what the path is otherwise."""
    head = f"{what} " if what else ""
    text = check_path(path, what or "path")
    if text.endswith(("/", os.sep)):
        raise FileError(f"{head}{text}: names a folder (ends with '/'); give a file name")
    p = Path(text)
    try:
        st = p.stat()
    except FileNotFoundError:
        st = None
        if p.is_symlink():  # a dangling link: writing would replace it (and not make its target)
            if not force:
                raise FileError(
                    f"{head}{p} exists (a symbolic link to a missing file); pass --force to replace it"
                ) from None
    except NotADirectoryError:  # a path below a file
        above = next((a for a in p.parents if a.exists() and not a.is_dir()), p.parent)
        raise FileError(f"{head}{p}: {above} is a file, not a folder") from None
    except OSError as exc:  # e.g. a loop of links
        raise FileError(f"{head}{p}: {exc.strerror}") from None
    if st is not None:
        if not stat.S_ISREG(st.st_mode):
            raise FileError(f"{head}{p} is {_kind(st.st_mode)}; manip writes regular files only")
        if not force:
            raise FileError(f"{head}{p} exists; pass --force to overwrite it")
    parent = p.parent
    if not parent.exists():
        existing = next((a for a in parent.parents if a.exists()), None)
        if existing is not None and not existing.is_dir():
            raise FileError(f"{head}{p}: {existing} is a file, not a folder")
        if parents:
            return p
        raise FileError(f"{head}{p}: folder {parent} does not exist")
    if not parent.is_dir():
        raise FileError(f"{head}{p}: {parent} is not a folder")
    return p


# ---------------------------------------------------------------- input files


def _input_mode(path: str, what: str) -> os.stat_result:
    """``os.stat`` of an input, or FileError naming it: missing, a dangling link, not allowed."""
    try:
        return os.stat(path)
    except FileNotFoundError:
        if os.path.islink(path):
            raise FileError(f"cannot read the {what} {path}: a symbolic link to a missing file", path=path) from None
        raise FileError(f"cannot read the {what} {path}: No such file or directory", path=path) from None
    except OSError as exc:  # ENOTDIR, ELOOP, EACCES on a folder above
        raise FileError(f"cannot read the {what} {path}: {exc.strerror}", path=path) from None


def _too_large(path: str, what: str, size: int, max_bytes: int) -> FileError:
    return FileError(
        f"cannot read the {what} {path}: {_bytes(size)}, larger than the limit of {_bytes(max_bytes)} for a {what}",
        path=path,
    )


def _bytes(n: int) -> str:
    for unit, shift in (("GiB", 30), ("MiB", 20), ("KiB", 10)):
        if n >= 1 << shift:
            return f"{n / (1 << shift):.3g} {unit}"
    return f"{n} bytes"


@contextlib.contextmanager
def open_input(path: str | os.PathLike, what: str, max_bytes: int):
    """The open binary file of a user's input (a DH file, an SRDF, joint samples...): a regular file
    of at most ``max_bytes``, checked before it is opened and again on the open file.

    It is opened with ``O_NONBLOCK`` (a FIFO swapped in after the check does not block the open) and
    ``O_NOCTTY``, then ``fstat`` must show a regular file of at most ``max_bytes``; blocking mode is
    restored for the reads. ``what`` names the input in every error ("DH file", "SRDF").

    Raises:
        FileError: ``cannot read the WHAT PATH: ...``: missing, a folder, a FIFO, a device, a socket,
            a dangling link, unreadable, or larger than ``max_bytes``.
    """
    text = check_path(path, f"the {what}")
    st = _input_mode(text, what)
    if not stat.S_ISREG(st.st_mode):
        raise FileError(f"cannot read the {what} {text}: {_kind(st.st_mode)}, not a regular file", path=text)
    if st.st_size > max_bytes:
        raise _too_large(text, what, st.st_size, max_bytes)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(text, flags)
    except OSError as exc:
        raise FileError(f"cannot read the {what} {text}: {exc.strerror}", path=text) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):  # swapped between the check and the open
            raise FileError(f"cannot read the {what} {text}: {_kind(st.st_mode)}, not a regular file", path=text)
        if st.st_size > max_bytes:
            raise _too_large(text, what, st.st_size, max_bytes)
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        f = os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise
    with f:
        yield f


def read_input(path: str | os.PathLike, what: str, max_bytes: int) -> bytes:
    """The bytes of a user's input file (see :func:`open_input`): at most ``max_bytes``, read whole;
    a file that grows past the bound while it is read is refused too."""
    with open_input(path, what, max_bytes) as f:
        try:
            data = f.read(max_bytes + 1)
        except OSError as exc:  # EISDIR cannot happen here; EIO, a file on a vanished mount
            raise FileError(f"cannot read the {what} {os.fspath(path)}: {exc.strerror}", path=path) from None
    if len(data) > max_bytes:
        raise _too_large(os.fspath(path), what, len(data), max_bytes)
    return data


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


def read_npy(f: IO[bytes], what: str, max_bytes: int, kinds: str = "biuf") -> np.ndarray:
    """One array of an open ``.npy`` stream (a file, or a member of an ``.npz``), its header read and
    checked before anything is allocated: format 1.0, 2.0 or 3.0, a dtype of one of the ``kinds``
    (numpy's letters: b bool, i/u integers, f floats, U text; never an object, so never a pickle), at
    most ``max_bytes`` of data, and that many bytes present. ``what`` names it in the errors
    ("the joint samples x.npy", "array 'centers' of the map m.npz").

    Raises:
        FileError: naming ``what``: not a .npy array, a dtype not allowed, too large, truncated.
    """
    fmt = np.lib.format
    try:
        version = fmt.read_magic(f)
        if version == (1, 0):
            shape, fortran, dtype = fmt.read_array_header_1_0(f)
        elif version in ((2, 0), (3, 0)):
            shape, fortran, dtype = fmt.read_array_header_2_0(f)
        else:
            raise ValueError(f"format version {version[0]}.{version[1]}")
    except (ValueError, EOFError, SyntaxError, TypeError) as exc:
        raise FileError(f"{what}: not a .npy array ({_shown(str(exc))})") from None
    if dtype.hasobject or dtype.kind not in kinds or dtype.itemsize == 0 or dtype.fields is not None:
        raise FileError(f"{what}: its dtype {_shown(str(dtype))} is not allowed (expected one of kinds {kinds!r})")
    count = math.prod(shape)  # Python integers: a header claiming 10^12 elements does not overflow
    size = count * dtype.itemsize
    if size > max_bytes:
        raise FileError(
            f"{what}: its header claims shape {_shown(str(shape))}, {_bytes(size)}, "
            f"above the limit of {_bytes(max_bytes)}"
        )
    data = f.read(size)
    if len(data) != size:
        raise FileError(f"{what}: truncated: its header claims {_bytes(size)}, the file holds {_bytes(len(data))}")
    return np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if fortran else "C").copy()


def output_dir(path: str | os.PathLike, what: str = "--out") -> Path:
    """An output folder: created if missing (with its parents); ManipError if it or a parent is a file,
    or its path is too long (``what``: the option, named in the error)."""
    p = Path(check_path(path, what))
    if p.exists() and not p.is_dir():
        raise FileError(f"{p} is {_kind(p.stat().st_mode) if not p.is_file() else 'a file'}, not a folder")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:  # a parent is a file (ENOTDIR / EEXIST), or read-only
        raise FileError(f"cannot make the folder {p}: {exc.strerror}") from None
    return p


def safe_name(text: object, fallback: str = "robot") -> str:
    """One safe file name made from input text (a robot's name): accents dropped (``é`` -> ``e``),
    every run of other characters than ``A-Z a-z 0-9 _ . -`` turned into one ``_``, no leading ``.``,
    ``-`` or ``_`` (no hidden file, no ``.``/``..``, nothing read as an option), no trailing ``.`` or
    ``_``, at most :data:`MAX_STEM` characters; ``fallback`` when nothing is left. The one rule for
    every output name the command line derives from what it read."""
    ascii_ = unicodedata.normalize("NFKD", str(text)).encode("ascii", "ignore").decode()
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", ascii_).lstrip("._-")[:MAX_STEM].rstrip("._")
    return name or fallback


def output_path(folder: str | os.PathLike, name: str) -> Path:
    """``folder / name`` for a file name made with :func:`safe_name`, checked: one plain name (no
    folder part, not ``.``/``..``), and the resolved path inside the resolved ``folder``.

    Raises:
        FileError: ``name`` is not one plain file name, or would resolve outside ``folder``.
    """
    base = Path(folder)
    if not name or name in (".", "..") or Path(name).name != name or "/" in name or os.sep in name or "\0" in name:
        raise FileError(f"{name!r}: expected one file name inside {base}", path=base)
    p = base / name
    if p.resolve().parent != base.resolve():  # e.g. through a link named like the output
        raise FileError(f"{p}: resolves outside the output folder {base}", path=base)
    return p


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived (raised by :func:`on_signal`): like KeyboardInterrupt it is not an
    Exception, so ``except Exception`` lets it through and every clean-up on the way out runs."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


class _Signals:
    """The command line's signal state (one per process)."""

    received: int | None = None  # the first SIGTERM / SIGHUP of this command
    raised = False  # Terminated has been raised once (later signals only count)
    holding = 0  # > 0 while an OutputSet moves its files into place: Terminated waits
    armed = False  # True while a command runs (main() sets it); otherwise a signal is only recorded


def signal_state() -> type[_Signals]:
    """The process's signal state (read by the command line's main())."""
    return _Signals


def on_signal(signum: int, frame=None) -> None:
    """The command line's SIGTERM / SIGHUP handler: record the signal and raise :class:`Terminated`
    in the main thread, once, while a command runs; deferred while an OutputSet is moved into place
    (the move then raises it when it is done)."""
    if _Signals.received is None:
        _Signals.received = signum
    if _Signals.armed and not _Signals.raised and not _Signals.holding:
        _Signals.raised = True
        raise Terminated(signum)


@contextlib.contextmanager
def _held():
    """No Terminated inside (a signal waits); raised at the end if one arrived (and none was yet)."""
    _Signals.holding += 1
    try:
        yield
    finally:
        _Signals.holding -= 1
    _pending()


def _pending(again: bool = False) -> None:
    """Raise Terminated now if a signal arrived while it could not be raised (``again``: even if it
    was raised once already, e.g. swallowed on its way out by a ``__del__``)."""
    if _Signals.received is not None and _Signals.armed and not _Signals.holding and (again or not _Signals.raised):
        _Signals.raised = True
        raise Terminated(_Signals.received)


class OutputSet:
    """The output files of one command, written as a set: each file goes to a hidden temporary
    folder inside the output folder (:meth:`path`), and :meth:`commit` (or leaving the ``with`` block
    without an error) moves them all into place; an error, Ctrl-C or a signal before that removes the
    temporary folder and leaves the output folder as it was. A signal during the moves waits until the
    set is complete. Existing files are refused up front unless ``force`` (then replaced; a failed
    move puts the old ones back).

    Args:
        folder: the output folder (made when the first file is staged, with its parents).
        names: the file names the command may write (from :func:`safe_name` where they come from input).
        force: replace existing files of those names.

    Raises:
        FileError: ``folder`` is a file; a name is not a plain file name; an output exists and ``force``
            is False, or is not a regular file.
    """

    def __init__(self, folder: str | os.PathLike, names: list[str], force: bool = False):
        self.folder = Path(check_path(folder, "--out"))
        for name in names:  # a name made from input (a robot's) is bounded by safe_name; this is the rest
            check_path(self.folder / name, "--out")
        if self.folder.exists() and not self.folder.is_dir():
            raise FileError(f"--out {self.folder}: a file, not a folder", path=self.folder)
        self.targets = {name: output_path(self.folder, name) for name in names}
        self.force = force
        self.staging: Path | None = None
        self.committed = False
        self.check()

    def check(self) -> None:
        """Refuse (FileError) outputs that exist without ``force`` or are not regular files."""
        if self.folder.is_dir():
            for target in self.targets.values():
                check_target(target, force=self.force)

    def path(self, name: str) -> Path:
        """Where to write output ``name`` now (inside the temporary folder)."""
        if name not in self.targets:
            raise FileError(f"{name!r} is not one of the outputs {', '.join(self.targets)}", path=self.folder)
        _pending(again=True)
        if self.staging is None:
            output_dir(self.folder)
            try:
                self.staging = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=self.folder))
            except OSError as exc:
                raise FileError(f"cannot write in {self.folder}: {exc.strerror}", path=self.folder) from None
        return self.staging / name

    def final(self, path: str | os.PathLike) -> Path:
        """The place in the output folder of a staged ``path`` (or of a name)."""
        return self.targets[Path(path).name]

    def written(self) -> list[Path]:
        """The final paths of the files staged so far, in the order of ``names``."""
        if self.staging is None:
            return []
        return [t for name, t in self.targets.items() if (self.staging / name).exists()]

    def commit(self) -> list[Path]:
        """Move the staged files into place, all of them or (on an error) none; returns their paths."""
        _pending(again=True)  # a signal swallowed on its way (e.g. in a __del__) still stops the set
        with _held():
            try:
                self.check()  # again: a file may have appeared while the command ran
                done = self._move()
            finally:
                self.discard()
            self.committed = True
        return done

    def _move(self) -> list[Path]:
        assert self.staging is not None or not self.written()
        moved: list[tuple[Path, Path | None]] = []
        try:
            for target in self.written():
                assert self.staging is not None
                old = None
                if target.exists():  # with force: kept until the whole set is in place
                    old = self.staging / f".old.{target.name}"
                    os.replace(target, old)
                moved.append((target, old))
                os.replace(self.staging / target.name, target)
        except BaseException as exc:
            for target, old in reversed(moved):
                with contextlib.suppress(OSError):
                    os.replace(old, target) if old is not None else target.unlink(missing_ok=True)
            if isinstance(exc, OSError):
                raise FileError(f"cannot write {self.folder}: {exc.strerror}", path=self.folder) from None
            raise
        return [target for target, _ in moved]

    def discard(self) -> None:
        """Remove the temporary folder and what is in it."""
        if self.staging is not None:
            with _held():
                shutil.rmtree(self.staging, ignore_errors=True)
                self.staging = None

    def __enter__(self) -> OutputSet:
        return self

    def __exit__(self, kind, exc, tb) -> None:
        if kind is None and not self.committed:
            self.commit()
        else:
            self.discard()


__all__ = [
    "write_atomic",
    "check_target",
    "check_path",
    "open_input",
    "read_input",
    "read_npy",
    "output_dir",
    "safe_name",
    "output_path",
    "OutputSet",
    "Terminated",
    "on_signal",
    "signal_state",
    "MAX_NAME_BYTES",
    "MAX_PATH_BYTES",
    "MAX_STEM",
]
