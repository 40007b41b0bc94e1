"""``manip identify``: inertial-parameter identification from joint samples (placeholder until the
identify module lands). A sub-command module of :mod:`manip.cli`."""

from __future__ import annotations

import argparse


def add_parser(sub) -> argparse.ArgumentParser:
    """The sub-command's parser, added to ``sub`` (registered in :data:`manip.cli.app.COMMANDS`)."""
    p = sub.add_parser("identify", help="inertial-parameter identification from joint samples")
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    return 0
