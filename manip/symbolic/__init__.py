"""Symbolic derivations from a DH table, as the notes do them by hand (sympy; the ``symbolic`` extra).

A symbolic table reads the DH file format where any parameter may be a name or a small expression
(``a: l1``, ``d: -d2``, ``com: [-l1/2, 0, 0]``): names become sympy symbols. The joint variables are
``theta{i}`` (revolute) and ``d{i}`` (prismatic); their table entries are the constant offsets. From
it: ^0T_n (:func:`fk`), the geometric Jacobian (:func:`jacobian`), det J (:func:`det`) and its zeros
(:func:`singularities`), the mass matrix (:func:`mass_matrix`) and the equations of motion by
Lagrange (:func:`equations_of_motion`). :func:`shorthand` prints them with the notes' c1, s12.
Angles given as numbers in degrees become exact multiples of pi. Entries are bounded before sympy
sees them (:func:`~manip.symbolic.table.parse_expr`: size, degree, numbers; at most
:data:`~manip.symbolic.table.MAX_SYMBOLIC_ROWS` rows); :func:`progress` shows a long derivation's.
"""

from __future__ import annotations

from .chain import fk, frames, jacobian, link_transform, progress  # noqa: F401 - link_transform: one row's ^{i-1}T_i
from .lagrange import EquationsOfMotion, equations_of_motion, mass_matrix
from .singular import det, manipulability, singularities
from .table import SymJoint, SymTable, from_dict, from_table, load, shorthand, to_numeric  # noqa: F401 - SymJoint: a row's type

__all__ = [
    "SymTable",
    "from_dict",
    "load",
    "from_table",
    "fk",
    "frames",
    "jacobian",
    "det",
    "manipulability",
    "singularities",
    "mass_matrix",
    "equations_of_motion",
    "EquationsOfMotion",
    "shorthand",
    "to_numeric",
    "progress",
]
