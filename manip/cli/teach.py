"""``manip teach``: the teach page of a robot (sliders per joint, the pose read out live, the DH
table, named poses), one offline HTML file, or served on 127.0.0.1. A sub-command module of :mod:`manip.cli`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .._util.io import check_target, output_path, safe_name, write_atomic


def add_parser(sub) -> argparse.ArgumentParser:
    """The sub-command's parser, added to ``sub`` (registered in :data:`manip.cli.app.COMMANDS`)."""
    p = sub.add_parser(
        "teach",
        help="a teach page: one slider per joint, the end effector's pose live (offline HTML)",
        description="Write ROBOT's teach page: the robot in MeshCat with a slider and a number box per "
        "joint (within its limits, in deg or m), the end effector's position, X-Y-Z fixed angles and "
        "4x4 pose read out live, the DH table and named poses of a DH robot, the manipulability and a "
        "near-singularity flag. Forward kinematics runs in the page: it works offline. With --serve the "
        "same page is served on 127.0.0.1 until Ctrl-C.",
    )
    p.add_argument("robot", metavar="ROBOT", help="a robot name, a URDF or a DH YAML file")
    p.add_argument("--out", metavar="FILE", help="the page (default: out/ROBOT_teach.html)")
    p.add_argument("--scene", metavar="SCENE.yaml", help="obstacles to show (toggled in the page)")
    p.add_argument("--serve", action="store_true", help="serve the page on 127.0.0.1 (Ctrl-C stops)")
    p.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    from ..collision import load_scene
    from ..robot.robot import Robot
    from ..viewer.viewer import Viewer

    robot = Robot.load(args.robot)
    out = Path(args.out) if args.out else output_path("out", f"{safe_name(robot.name)}_teach.html")
    if out.parent.is_dir():
        check_target(out, force=args.force)
    with Viewer(robot, verbose=False) as viewer:
        if robot.table is not None:
            viewer.show_frames()
        if args.scene:
            viewer.show_scene(load_scene(robot, args.scene))
        page = viewer.teach()
    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out, page, force=args.force)
    print(f"wrote {out} ({len(page) / 1e6:.1f} MB, offline)")
    if not args.serve:
        return 0
    return _serve(out)


def _serve(path: Path) -> int:
    import functools
    import http.server
    import threading

    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(path.parent))
    handler.log_message = lambda *a, **k: None  # type: ignore[attr-defined]  # quiet
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    print(
        f"serving http://127.0.0.1:{server.server_address[1]}/{path.name} on 127.0.0.1 only; Ctrl-C stops",
        file=sys.stderr,
        flush=True,
    )
    try:
        thread.join()
    except KeyboardInterrupt:
        pass
    finally:
        server.shutdown()
        server.server_close()
    return 0
