"""Type aliases and protocols of the public API (a leaf module; annotations only).

``ArrayLike`` in (lists, tuples, numpy arrays), ``np.ndarray`` out; a pose is a 4x4 array or a
``pin.SE3``; a path is a ``str`` or an ``os.PathLike``.
"""

from __future__ import annotations

import os
from typing import Any, Protocol, Union

import numpy as np
from numpy.typing import ArrayLike

#: a 4x4 homogeneous transform (array-like) or a pin.SE3
PoseLike = Union[ArrayLike, Any]  # noqa: UP007 - a runtime alias: | needs Python 3.10 objects
#: a file path
PathLike = Union[str, "os.PathLike[str]"]  # noqa: UP007


class KinematicModel(Protocol):
    """What a module that only samples and evaluates kinematics needs of a Robot (e.g.
    :func:`manip.workspace.sample`): its Pinocchio model and data, sizes, frames and limits."""

    @property
    def model(self) -> Any: ...

    @property
    def data(self) -> Any: ...

    @property
    def nq(self) -> int: ...

    def frame_id(self, frame: str | None = None) -> int: ...

    def random_q(self, rng: np.random.Generator | int | None = None, n: int | None = None) -> np.ndarray: ...


__all__ = ["ArrayLike", "PoseLike", "PathLike", "KinematicModel"]
