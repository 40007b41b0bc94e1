"""Numerical IK for any robot (course notes, chapter 4): the scalar damped least-squares solver
(:mod:`.scalar`), the batch solver (:mod:`.batch`) with its numpy path (:mod:`.stacked`) and compiled
kernel (:mod:`.kernel`, on the chain of :mod:`.chain`), their options and target check
(:mod:`.options`), the seed library (:mod:`.seeds`), finite joint bounds (:mod:`.limits`), the IK view
of a robot (:mod:`.view`) and what is kept per robot (:mod:`.cache`)."""

from .batch import BatchIKResult, solve_batch
from .options import IKOptions
from .scalar import IKResult, solve, verify

__all__ = ["IKOptions", "IKResult", "solve", "verify", "BatchIKResult", "solve_batch"]
