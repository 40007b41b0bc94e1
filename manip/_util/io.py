"""File output: atomic writes into regular files only, output folders, safe output names and sets
of outputs written whole or not at all (a leaf: imports only errors).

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
import os
import re
import shutil
import stat
import tempfile
import unicodedata
from pathlib import Path

from ..errors import FileError

MAX_NAME_BYTES = 255  # the longest file name most file systems take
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
        self.folder = Path(folder)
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
    "output_dir",
    "safe_name",
    "output_path",
    "OutputSet",
    "Terminated",
    "on_signal",
    "signal_state",
    "MAX_NAME_BYTES",
    "MAX_STEM",
]
