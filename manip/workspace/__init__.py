"""The workspace (course notes, chapter 4): sampled end-effector points (:mod:`.sampling`) and
reachability / dexterity maps over a voxel grid (:mod:`.maps`), in process or on a Dask cluster."""

from .maps import TASKS, ReachabilityMap, reachability_map, task_of
from .orientations import about_z, so3
from .sampling import bounds, radial_range, sample

__all__ = [
    "sample",
    "bounds",
    "radial_range",
    "reachability_map",
    "ReachabilityMap",
    "task_of",
    "TASKS",
    "so3",
    "about_z",
]
