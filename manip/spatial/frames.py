"""Transform equations over named frames (notes, chapter 2, section 2.7, Figs. 2.14-2.16).

A :class:`FrameGraph` holds frames as nodes and known transforms ``T_parent_child`` as edges. Any
transform between two connected frames is the product along the path between them, each edge
inverted when it is walked against its direction -- the notes' "transform equations", e.g. the bolt
relative to the hand of Example 2.6: ^T T_G = (^B T_T)^-1 ^B T_S ^S T_G.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from .._util import checks as _checks
from .._util.types import PoseLike
from ..errors import FrameLoopError, FrameNotFound, FramesNotConnected, ShapeError
from .rotation import inv, rotation_angle


class FrameGraph:
    """Named frames joined by known homogeneous transforms.

    Poses are 4x4 arrays (a ``pin.SE3`` is accepted); ``T_a_b`` maps b-coordinates to
    a-coordinates (the notes' ^A T_B).

    Example (notes, Example 2.6, the bolt relative to the hand):
        >>> from manip.spatial import transform
        >>> g = FrameGraph()
        >>> g.add("B", "T", transform(p=[0.5, 0.0, 0.4]))   # base -> tool (hand)
        >>> g.add("B", "S", transform(p=[0.6, 0.1, 0.0]))   # base -> station
        >>> g.add("S", "G", transform(p=[0.0, 0.0, 0.2]))   # station -> goal (bolt)
        >>> g.transform("T", "G")[:3, 3].round(3)
        array([ 0.1,  0.1, -0.2])
    """

    def __init__(self, tol: float = 1e-9):
        self.tol = float(tol)
        self._edges: dict[str, dict[str, np.ndarray]] = {}

    @property
    def frames(self) -> list[str]:
        """Every frame name, sorted."""
        return sorted(self._edges)

    def __contains__(self, name: str) -> bool:
        return name in self._edges

    def add(self, parent: str, child: str, T_parent_child: PoseLike) -> None:
        """Record that frame ``child`` is at ``T_parent_child`` relative to ``parent``.

        If the two frames are already linked through other transforms, the new one closes a loop:
        it must agree with the existing chain to within ``tol`` (rotation [rad] + translation [m]),
        otherwise :class:`~manip.errors.FrameLoopError` names the loop and nothing is added.
        """
        for name, arg in ((parent, "parent"), (child, "child")):
            if not isinstance(name, str) or not name:
                raise ShapeError(arg, "a non-empty frame name", repr(name))
        if parent == child:
            raise ShapeError("child", f"a frame other than the parent {parent!r}", repr(child))
        T = _checks.pose(T_parent_child, "T_parent_child")
        if parent in self._edges and child in self._edges:
            path = self._path(parent, child)
            if path is not None:
                err = _mismatch(self._along(path), T)
                if err > self.tol:
                    raise FrameLoopError(path + [parent], err)
        self._edges.setdefault(parent, {})[child] = T
        self._edges.setdefault(child, {})[parent] = inv(T)

    def transform(self, a: str, b: str) -> np.ndarray:
        """``T_a_b``: frame ``b`` relative to frame ``a`` [4x4], along any path of known transforms.

        Raises:
            FrameNotFound: ``a`` or ``b`` is unknown (the message lists the known frames).
            FramesNotConnected: both are known but no chain of transforms joins them.
        """
        for name in (a, b):
            if name not in self._edges:
                raise FrameNotFound(name, self._edges)
        if a == b:
            return np.eye(4)
        path = self._path(a, b)
        if path is None:
            raise FramesNotConnected(a, b)
        return self._along(path)

    def path(self, a: str, b: str) -> list[str]:
        """The frames walked from ``a`` to ``b`` (both included) by :meth:`transform`."""
        for name in (a, b):
            if name not in self._edges:
                raise FrameNotFound(name, self._edges)
        path = self._path(a, b)
        if path is None:
            raise FramesNotConnected(a, b)
        return path

    def _path(self, a: str, b: str) -> list[str] | None:
        previous: dict[str, str | None] = {a: None}
        queue = deque([a])
        while queue:
            node = queue.popleft()
            if node == b:
                out, at = [b], previous[b]
                while at is not None:
                    out.append(at)
                    at = previous[at]
                return out[::-1]
            for nxt in self._edges[node]:
                if nxt not in previous:
                    previous[nxt] = node
                    queue.append(nxt)
        return None

    def _along(self, path: list[str]) -> np.ndarray:
        T = np.eye(4)
        for u, v in zip(path, path[1:]):
            T = T @ self._edges[u][v]
        return T


def _mismatch(T1: np.ndarray, T2: np.ndarray) -> float:
    """Rotation angle [rad] plus translation distance [m] between two poses."""
    angle = rotation_angle(T1[:3, :3].T @ T2[:3, :3])
    return float(angle + np.linalg.norm(T1[:3, 3] - T2[:3, 3]))


__all__ = ["FrameGraph"]
