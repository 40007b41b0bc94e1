"""``manip workspace``: the reachability map of a robot, in process or on a Dask cluster; writes the
map (.npz), slice plots (PNG) and a page of the voxels in MeshCat. A sub-command module of :mod:`manip.cli`."""

from __future__ import annotations

import argparse
from pathlib import Path

from .._util.io import OutputSet, safe_name
from ..distributed import check_client
from ..errors import ArgumentError, ManipError


def add_parser(sub) -> argparse.ArgumentParser:
    """The sub-command's parser, added to ``sub`` (registered in :data:`manip.cli.app.COMMANDS`)."""
    p = sub.add_parser(
        "workspace",
        help="the reachability map of a robot (voxels x orientations by IK), its plots and page",
        description="Lay a voxel grid over the robot's workspace and solve IK for --orientations tool "
        "orientations per voxel (course ch. 4: reachable where one is reached, dexterous where all are). "
        "Writes ROBOT_reachability.npz, slice plots and ROBOT_reachability.html to --out. With "
        "--scheduler ADDRESS the voxels are solved on a Dask cluster ('local': this machine's cores).",
    )
    p.add_argument("robot", metavar="ROBOT", help="a robot name, a URDF or a DH YAML file")
    p.add_argument("--resolution", type=float, default=0.05, help="voxel edge [m] (default 0.05)")
    p.add_argument("--orientations", type=int, default=50, help="orientations per voxel (default 50)")
    p.add_argument("--scene", metavar="SCENE.yaml", help="obstacles: only collision-free solutions count")
    p.add_argument("--seed", type=int, default=0, help="seed of the IK restarts (default 0)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler (tcp://host:8786) or 'local'")
    p.add_argument("--out", default="out", metavar="DIR", help="where to write the map, plots and page")
    p.add_argument("--force", action="store_true", help="overwrite existing outputs")
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    import numpy as np

    from ..collision import load_scene
    from ..robot.robot import Robot
    from ..viewer import plot, voxels
    from ..viewer.viewer import Viewer
    from ..workspace import reachability_map, task_of

    try:  # the one check of a client (manip.distributed.check_client), before the robot loads, naming the option
        check_client(args.scheduler)
    except ManipError:
        expected = "a Dask scheduler address tcp://HOST:PORT or 'local'"
        raise ArgumentError(argument="--scheduler", value=args.scheduler, expected=expected) from None
    robot = Robot.load(args.robot)
    out = Path(args.out)
    stem = safe_name(robot.name)
    planes = ["xy"] if task_of(robot).startswith("planar") else ["xz", "xy"]
    data, page = f"{stem}_reachability.npz", f"{stem}_reachability.html"
    pngs = [f"{stem}_reachability_{plane}.png" for plane in planes]
    with OutputSet(out, [data, *pngs, page], force=args.force) as outs:  # refused before the (long) computation
        scene = load_scene(robot, args.scene) if args.scene is not None else None
        m = reachability_map(
            robot,
            resolution=args.resolution,
            orientations=args.orientations,
            scene=scene,
            seed=args.seed,
            client=args.scheduler,
            progress=True,
        )
        print(m.summary())
        reached = m.reachability > 0
        if reached.any():
            print(
                f"  reachability index over the reached voxels: mean {m.reachability[reached].mean():.3f}; "
                f"best manipulability {np.nanmax(m.manipulability):.4g}"
            )
        m.save(outs.path(data))
        layers = (m.reachability.reshape(m.shape) > 0).sum(axis=(0, 1))  # reached voxels per z layer
        z_best = float(m.origin[2] + int(np.argmax(layers)) * m.resolution)
        for plane, png in zip(planes, pngs):  # xz through y = 0; xy through the z layer with the most reached
            offset = 0.0 if plane == "xz" else z_best
            plot.reachability(m, outs.path(png), plane=plane, offset=offset, floor=voxels.floor_height(robot))
        with Viewer(robot, verbose=False) as viewer:  # translucent voxels above the floor, a cut-away and a legend
            voxels.save_page(viewer, m, outs.path(page))
        written = outs.commit()
    print(f"wrote {', '.join(map(str, written[:-1]))} and {written[-1]}")
    return 0
