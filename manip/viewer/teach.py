"""The teach page (private; built by :meth:`manip.viewer.Viewer.teach`): a saved MeshCat page plus a
panel of joint sliders whose forward kinematics runs in the page, from the model's kinematic tree
exported by Python (joint placements, axes, types; the visuals' placements). No server is needed.

The page's FK is Pinocchio's recursion oMi = oMi[parent] M_i X_i(q_i) with X_i a rotation about (or
a translation along) the joint's axis; the pose readout keeps the full-precision matrix in the
``data-pose`` attribute of ``#pose`` (row-major), for tests and for copying.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..errors import RobotError

_PANEL = (Path(__file__).with_name("teach_panel.html")).read_text(encoding="utf-8")  # the panel's HTML, CSS and JS


def kinematics(robot, visual_model, node_name, frames: dict, labels: dict, obstacles_shown: bool, q, pin) -> dict:
    """The kinematic tree the page's FK needs: per joint its parent, placement, type and axis (from
    its motion subspace), limits and starting value; per visual (and drawn frame, and frame label:
    ``labels`` maps its node to (frame, rise, height, aspect)) its joint and placement; the end
    effector; the DH table and named poses; the manipulability's reference; why the start is not
    the neutral pose, when it is not."""
    # One function of 70-odd lines on purpose: it writes one JSON document for the page's script, field
    # by field in the order the page reads them; its parts share the model, its data and the q start.
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, robot.neutral())

    def value(jm, x) -> float:  # one value per joint: q_i, or the angle of a continuous joint's (cos, sin)
        return float(x[jm.idx_q]) if jm.nq == 1 else float(math.atan2(x[jm.idx_q + 1], x[jm.idx_q]))

    joints = []
    for j in range(1, model.njoints):
        jm = model.joints[j]
        if jm.nv != 1:
            raise RobotError(
                f"{robot.name}: the teach page moves 1-DoF joints; {model.names[j]!r} is {jm.shortname()}",
                robot=robot.name,
            )
        S = np.array(data.joints[j].S).reshape(6)  # the motion subspace [v, w] in the joint's frame
        kind = "P" if np.linalg.norm(S[3:]) < 1e-12 else "R"
        lo, hi = (float(robot.lower[jm.idx_q]), float(robot.upper[jm.idx_q])) if jm.nq == 1 else (-math.pi, math.pi)
        if not (math.isfinite(hi - lo) and hi - lo < 1e6):
            lo, hi = (-math.pi, math.pi) if kind == "R" else (-1.0, 1.0)
        joints.append(
            {
                "name": model.names[j],
                "parent": int(model.parents[j]),
                "kind": kind,
                "axis": (S[:3] if kind == "P" else S[3:]).tolist(),
                "lower": lo,
                "upper": hi,
                "unit": 1.0 if kind == "P" else math.pi / 180,
                "start": value(jm, q),
                "M": model.jointPlacements[j].homogeneous.ravel().tolist(),
            }
        )
    visuals = []
    for obj in visual_model.geometryObjects:
        S = np.diag(np.concatenate([obj.meshScale, [1.0]]))
        visuals.append(
            {
                "path": node_name(obj, pin.GeometryType.VISUAL),
                "joint": int(obj.parentJoint),
                "M": (obj.placement.homogeneous @ S).ravel().tolist(),
            }
        )
    for name, fid in frames.items():
        f = model.frames[fid]
        visuals.append(
            {"path": f"frames/{name}", "joint": int(f.parentJoint), "M": f.placement.homogeneous.ravel().tolist()}
        )
    for path, (name, up, height, aspect) in labels.items():
        f = model.frames[frames[name]]
        visuals.append(
            {
                "path": path,
                "joint": int(f.parentJoint),
                "M": f.placement.homogeneous.ravel().tolist(),
                "label": [up, height, aspect],
            }
        )
    ee = model.frames[robot.frame_id()]
    poses = {  # a DH table's configurations and the SRDF's group states (Robot.named_poses)
        k: [value(model.joints[j], np.asarray(v)) for j in range(1, model.njoints)]
        for k, v in robot.named_poses.items()
    }
    # "near a singularity": manipulability below 1e-3 of its median over random configurations
    sample = robot.random_q(np.random.default_rng(0), 200)
    cols = robot.chain_joints()
    w = [float(np.prod(np.linalg.svd(robot.jacobian(x)[:, cols], compute_uv=False))) for x in sample]
    kinematics = {
        "title": f"{robot.name}: teach",
        "joints": joints,
        "visuals": visuals,
        "poses": poses,
        "ee": {"name": ee.name, "joint": int(ee.parentJoint), "M": ee.placement.homogeneous.ravel().tolist()},
        "chain": [j - 1 for j in robot.chain_joint_ids()],
        "dh": None if robot.table is None else robot.table.describe(),
        "toggles": (["frames"] if frames else []) + (["obstacles"] if obstacles_shown else []),
        "near": 1e-3,
        "w_ref": float(np.median(w)) or 1.0,
        "start_note": start_note(robot, q),
    }
    return kinematics


def start_note(robot, q) -> str:
    """Why the page starts where it does, when that is not the neutral pose: the joints whose
    neutral value lies outside their limits, moved to the middle of their range (``Robot.home``);
    "" when the start is the neutral pose."""
    neutral = robot.neutral()
    q = np.asarray(q, dtype=float)
    if np.allclose(q, neutral, atol=1e-12):
        return ""
    model = robot.model
    outside = [
        model.names[j]
        for j in range(1, model.njoints)
        for i in range(model.joints[j].idx_q, model.joints[j].idx_q + model.joints[j].nq)
        if not (robot.lower[i] - 1e-12 <= neutral[i] <= robot.upper[i] + 1e-12)
    ]
    outside = list(dict.fromkeys(outside))
    if outside and np.allclose(q, robot.home(), atol=1e-12):
        return (
            "Starts at the home pose, not the neutral one (all zeros): the neutral value of "
            + ", ".join(outside)
            + " lies outside its limits, so it starts at the middle of its range."
        )
    return "Starts at the configuration given, not the neutral one."


def script_json(data) -> str:
    """``data`` as JSON text that can stand inside an HTML ``<script>`` element whatever its strings
    hold: ``<``, ``>`` and ``&`` are written ``\\u003c``, ``\\u003e``, ``\\u0026`` (so no ``</script>``,
    ``<!--`` or ``<script`` can end or re-open the element), U+2028 and U+2029 as escapes too. Not a
    number (NaN, inf) is refused by name: it is not JSON."""
    try:
        text = json.dumps(data, allow_nan=False)
    except ValueError:
        raise RobotError("teach page: the model's kinematics hold a number that is not finite (NaN or inf)") from None
    for c, escaped in _SCRIPT_ESCAPES.items():
        text = text.replace(c, escaped)
    return text


_SCRIPT_ESCAPES = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026", "\u2028": "\\u2028", "\u2029": "\\u2029"}


def page(static_html: str, kinematics: dict) -> str:
    """The teach page: ``static_html`` (a saved MeshCat page) with the slider panel and its FK. The
    kinematics travel as inert JSON (:func:`script_json`, read with ``JSON.parse``) and every name is
    put into the page as text (the panel's script builds its DOM with text nodes, never markup)."""
    panel = _PANEL.replace("__KINEMATICS__", script_json(kinematics))
    return static_html.replace("</body>", panel + "</body>") if "</body>" in static_html else static_html + panel


__all__ = ["page"]
