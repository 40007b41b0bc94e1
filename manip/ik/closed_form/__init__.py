"""Closed-form IK of DH tables (course notes, chapter 4): the general solver (:mod:`.general`), its
plain-float path for the PUMA family (:mod:`.floats`), the vectorised batch (:mod:`.batch`) and the
tables that have a closed form (:mod:`.tables`)."""

from .batch import AnalyticBatch, analytic_batch
from .general import AnalyticSolution, analytic

__all__ = ["AnalyticSolution", "analytic", "AnalyticBatch", "analytic_batch"]
