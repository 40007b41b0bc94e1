"""With path constraints the search's default budget is CONSTRAINED_TIME_LIMIT (the projection
planner is Python, 1 s left most problems unsolved), without them DEFAULT_TIME_LIMIT; a budget the
caller gives stands either way."""

from __future__ import annotations

import pytest

from manip import Robot
from manip.collision import Scene
from manip.planning import PlanStatus, plan
from manip.planning import planner as planner_module
from manip.planning.constraints import PositionConstraint

BOX = PositionConstraint(center=(1.0, 0.0, 0.0), size=(3.0, 4.0, 1.0))  # holds planar2's whole reach


@pytest.mark.parametrize(
    ("constraints", "time_limit", "expected"),
    [
        ([BOX], None, planner_module.CONSTRAINED_TIME_LIMIT),
        (None, None, planner_module.DEFAULT_TIME_LIMIT),
        ([BOX], 0.5, 0.5),
    ],
)
def test_the_default_budget_follows_the_constraints(monkeypatch, constraints, time_limit, expected):
    seen = []

    def search(*args, **kwargs):  # the budgets plan hands to its search, and a failed search
        seen.append(args[7])
        return "nothing", None, (0.0, 0.0), 0

    monkeypatch.setattr(planner_module, "_search", search)
    arm = Robot.load("planar2")
    res = plan(arm, Scene(arm), [-0.7, 0.3], [0.7, 0.3], constraints=constraints, time_limit=time_limit)
    assert not res.success and res.status is PlanStatus.SEARCH_FAILED
    assert seen == [(expected, None)]
    assert planner_module.CONSTRAINED_TIME_LIMIT > planner_module.DEFAULT_TIME_LIMIT
