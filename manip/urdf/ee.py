"""The default end effector of a model (private; re-exported as :func:`manip.robot.default_ee`)."""

from __future__ import annotations

import pinocchio as pin


def default_ee(model: pin.Model) -> str:
    """The default end-effector frame of a model: the last link of its longest serial chain.

    Among the leaf links, those below the most movable joints are kept; if several remain (two
    fingers, or a flange with tool frames), their deepest common ancestor link is taken, unless the
    branches part in the first half of the chain (two arms of equal length, as Baxter's): then the
    first arm's.
    """
    frames = model.frames
    bodies = [k for k, f in enumerate(frames) if f.type == pin.FrameType.BODY]
    if not bodies:
        return frames[len(frames) - 1].name
    parents = {frames[k].parentFrame for k in range(1, len(frames))}
    leaves = [k for k in bodies if k not in parents] or bodies

    def depth(k: int) -> int:  # movable joints above frame k
        j, n = frames[k].parentJoint, 0
        while j != 0:
            n += model.joints[j].nv > 0
            j = model.parents[j]
        return n

    def body_ancestors(k: int) -> list[int]:  # k and the links above it, nearest first
        out = []
        while k != 0:
            if frames[k].type == pin.FrameType.BODY:
                out.append(k)
            k = frames[k].parentFrame
        return out

    best = max(depth(k) for k in leaves)
    deepest = [k for k in leaves if depth(k) == best]

    def meet(group: list[int]) -> list[int]:  # the links above every frame of the group, nearest first
        common = body_ancestors(group[0])
        for k in group[1:]:
            others = set(body_ancestors(k))
            common = [c for c in common if c in others]
        return common

    common = meet(deepest)
    if common and depth(common[0]) < best / 2:
        # branches that part in the first half of the chain are separate arms of equal length
        # (Baxter's, tiago_dual's), not fingers or tool frames: keep the first arm's
        common = meet([k for k in deepest if (m := meet([deepest[0], k])) and depth(m[0]) >= best / 2])
    return frames[common[0] if common else deepest[0]].name
