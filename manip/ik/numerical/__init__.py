"""Numerical IK for any robot (course notes, chapter 4): the scalar damped least-squares solver
(:mod:`.solve`), the batch solver (:mod:`.batch`) with its numpy path (:mod:`.stacked`) and compiled
kernel (:mod:`.kernel`, on the chain of :mod:`.chain`), the seed library (:mod:`.seeds`), finite joint
bounds (:mod:`.limits`) and the IK view of a robot (:mod:`.view`)."""

from .batch import BatchIKResult, solve_batch
from .scalar import IKResult, solve, verify

__all__ = ["IKResult", "solve", "verify", "BatchIKResult", "solve_batch"]
