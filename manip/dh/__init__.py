"""Denavit-Hartenberg tables (course notes, chapter 3): the table and its joints (:mod:`.table`), the
YAML file format (:mod:`.file`), its validation (:mod:`.validate`), the printed table
(:mod:`.describe`), and kinematic calibration (:mod:`.calibrate`, on the error model of
:mod:`.errormodel`; imported on use: ``from manip.dh.calibrate import calibrate``)."""

from .table import (
    ANGLE_UNITS,
    CONVENTIONS,
    INERTIA_CHECKS,
    JOINT_KEYS,
    JOINT_TYPES,
    LENGTH_UNITS,
    MOTOR_KEYS,
    TABLE_KEYS,
    DHJoint,
    DHTable,
    Motor,
    dh_matrix,
)

__all__ = [
    "ANGLE_UNITS",
    "CONVENTIONS",
    "DHJoint",
    "DHTable",
    "INERTIA_CHECKS",
    "JOINT_KEYS",
    "JOINT_TYPES",
    "LENGTH_UNITS",
    "MOTOR_KEYS",
    "Motor",
    "TABLE_KEYS",
    "dh_matrix",
]
