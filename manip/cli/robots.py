"""``manip robots``: the robot names ``Robot.load`` (and every sub-command's ROBOT) takes: the bundled
course robots and example-robot-data's, each with its DOF, whether its base floats, and whether a
standard DH table is extracted from it. A sub-command module of :mod:`manip.cli`.

The cost is stated in the help: the course robots' DH files are read (milliseconds); each
example-robot-data URDF's kinematics is read by Pinocchio alone (no meshes, no strict manip reading,
no collision geometry): about 0.05 s a robot, 3 to 10 s for all 72 (by the machine's load);
``--names`` prints the names only, at once.
"""

from __future__ import annotations

import argparse
import os
import sys

from .._util import report as rp


def add_parser(sub) -> argparse.ArgumentParser:
    """The sub-command's parser, added to ``sub`` (registered in :data:`manip.cli.app.COMMANDS`)."""
    p = sub.add_parser(
        "robots",
        help="list the robot names: the bundled course robots and example-robot-data's",
        description="List the names ROBOT takes (besides a URDF or DH YAML file): the bundled course "
        "robots, with their DH tables, and the example-robot-data robots, with their DOF (nv), a "
        "floating base, and whether a standard DH table is extracted from the chain to the end "
        "effector (manip urdf2dh). Reads each URDF's kinematics with Pinocchio, no meshes: a few "
        "seconds for all; --names prints the names alone at once.",
    )
    p.add_argument("--names", action="store_true", help="only the names, one a line (no URDF is read)")
    p.set_defaults(run=run)
    return p


def _course_rows() -> list[list[str]]:
    from ..dh.table import DHTable
    from ..robot.robot import bundled_robots, robots_dir

    rows = []
    for name in bundled_robots():
        table = DHTable.load(robots_dir() / f"{name}.dh.yaml")
        kinds = "".join("R" if j.revolute else "P" for j in table.joints)
        rows.append([name, "course", str(table.n), "no", f"yes: the table itself ({kinds})"])
    return rows


def _erd_row(name: str, loader) -> list[str]:
    """One example-robot-data robot's row, from its URDF's kinematics alone (Pinocchio, no meshes)."""
    import pinocchio as pin
    from example_robot_data import robots_loader as rl

    from ..errors import ManipError
    from ..robot.robot import NAMED_EE
    from ..urdf import to_dh
    from ..urdf.ee import default_ee

    if not loader.urdf_filename:
        return [name, "example-robot-data", "-", "-", "no URDF model (not loadable)"]
    rel = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    try:
        path = os.path.join(loader.model_path or rl.getModelPath(rel), rel)
        model = (
            pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
            if loader.free_flyer
            else pin.buildModelFromUrdf(path)
        )
    except (OSError, ValueError, RuntimeError) as exc:  # a missing package or an unreadable URDF
        return [name, "example-robot-data", "-", "-", f"not readable here ({str(exc).splitlines()[0][:60]})"]
    if loader.free_flyer:
        return [name, "example-robot-data", str(model.nv), "yes", "no (a floating base)"]
    try:
        table = to_dh(model, tip_link=NAMED_EE.get(name))
    except ManipError as exc:
        return [name, "example-robot-data", str(model.nv), "no", f"no ({str(exc).splitlines()[0][:60]})"]
    tip = NAMED_EE.get(name) or default_ee(model)
    return [name, "example-robot-data", str(model.nv), "no", f"yes: {table.n} joints to {tip}"]


def run(args) -> int:
    from ..robot.robot import bundled_robots

    try:
        from example_robot_data import robots_loader as rl

        erd = dict(rl.ROBOTS)
    except ImportError:  # pragma: no cover - a dependency
        erd = {}
        print("(example-robot-data-loaders is not installed: course robots only)", file=sys.stderr)
    if args.names:
        print("\n".join([*bundled_robots(), *erd]))
        return 0
    rows = _course_rows() + [_erd_row(name, loader) for name, loader in erd.items()]
    print(
        f"{len(bundled_robots())} course robots (DH tables) and {len(erd)} example-robot-data robots; "
        "DOF = nv (velocity coordinates); any of these names is a ROBOT argument"
    )
    print(rp.table(["name", "source", "DOF", "floating base", "DH table"], rows))
    return 0
