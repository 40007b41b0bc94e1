"""The ``manip`` command line: ``main(argv=None) -> int``.

Every sub-command turns a :class:`~manip.errors.ManipError` into one line on stderr and exit
status 2, with no traceback; files are written atomically (see :func:`write_atomic`).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

from .errors import ManipError


def write_atomic(path: str | os.PathLike, text: str, force: bool = False) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename: never a half-written file.

    Raises:
        ManipError: ``path`` exists and ``force`` is False, or its directory does not exist.
    """
    path = Path(path)
    if path.exists() and not force:
        raise ManipError(f"{path} exists; pass --force to overwrite it")
    if not path.parent.is_dir():
        raise ManipError(f"{path}: directory {path.parent} does not exist")
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every sub-command."""
    parser = argparse.ArgumentParser(
        prog="manip",
        description="Robot algorithms of the robotics course on Pinocchio.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = sub.add_parser("demo", help="run the main job on the bundled default robot and report")
    p.add_argument("--quick", action="store_true", help="a shorter run (used by the test suite)")
    p.set_defaults(run=_cmd_demo)
    return parser


def _cmd_demo(args) -> int:
    from . import demo

    return demo.run(quick=args.quick)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``manip`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except ManipError as exc:
        print(f"manip {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. `manip ... | head`
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
