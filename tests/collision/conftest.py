"""Shared fixtures of the collision tests."""

from __future__ import annotations

import warnings

import pytest

from manip import Robot
from manip.collision import Scene
from tests.support.recheck import BENCH_BOXES


@pytest.fixture(scope="module")
def bench_panda():
    """(scene, its sphere checker): the Panda among bench_planning's wall and table."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = Scene(Robot.load("panda"))
    for name, size, T in BENCH_BOXES:
        s.add_box(name, size, T)
    return s, s.sphere_checker()
