"""manip.plot: every figure is written as a PNG with labelled axes."""

import numpy as np
import pytest

from manip import Robot, control, sim, workspace
from manip import trajectory as tr
from manip.errors import ManipError
from manip.viewer import plot


def _is_png(path):
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 5000


def test_all_figures(tmp_path):
    puma = Robot.load("puma560")
    traj = tr.quintic(puma.table.configurations["qz"], puma.table.configurations["qn"], 2.0)
    assert _is_png(plot.trajectory(traj, tmp_path / "traj.png", robot=puma))
    arm = Robot.load("planar2")
    ref = tr.quintic([0.0, 0.0], [0.5, -0.5], 1.0)
    runs = {
        "PD": sim.simulate(arm, control.PD(200.0, 30.0, ref), 1.5, 1e-3, [0.0, 0.0]),
        "computed torque": sim.simulate(arm, control.ComputedTorque(arm, 100.0, 20.0, ref), 1.5, 1e-3, [0.0, 0.0]),
    }
    assert _is_png(plot.tracking(runs, tmp_path / "tracking.png"))
    t = np.linspace(0, 2, 2001)
    assert _is_png(plot.step_response(t, control.step_response(0.6, 8.0, t), 1.0, tmp_path / "step.png"))
    assert _is_png(plot.workspace(workspace.sample(arm, 2000, seed=0), tmp_path / "ws2d.png"))
    assert _is_png(plot.workspace(workspace.sample(puma, 2000, seed=0), tmp_path / "ws3d.png"))
    assert _is_png(plot.manipulability(t, 1 + np.sin(t), tmp_path / "w.png"))


def test_errors(tmp_path):
    arm = Robot.load("planar2")
    res = sim.simulate(arm, None, 0.1, 1e-2, [0.0, 0.0])
    with pytest.raises(ManipError, match="no reference"):
        plot.tracking({"passive": res}, tmp_path / "x.png")
    with pytest.raises(ManipError, match="does not exist"):
        plot.manipulability([0, 1], [1, 2], tmp_path / "missing" / "w.png")


def test_figures_read_well(tmp_path, monkeypatch):
    """The tracking plot's log axis is not stretched by a floor under exact zeros (the error at
    t = 0), the manipulability plot names its x axis, the trajectory plot has its legend."""
    figures = []
    save = plot._save
    monkeypatch.setattr(plot, "_save", lambda fig, path: figures.append(fig) or save(fig, path))
    arm = Robot.load("planar2")
    ref = tr.quintic([0.0, 0.0], [0.5, -0.5], 1.0)
    run = sim.simulate(arm, control.PD(200.0, 30.0, ref), 1.0, 1e-3, [0.0, 0.0])
    assert run.tracking_error[0].max() == 0.0  # an exact zero to plot
    plot.tracking({"PD": run}, tmp_path / "t.png")
    low = figures[-1].axes[0].get_ylim()[0]
    positive = np.degrees(np.abs(run.tracking_error).max(axis=1))
    assert low > 0.1 * positive[positive > 0].min()
    plot.manipulability(np.linspace(0, 1, 11), np.linspace(1, 2, 11), tmp_path / "m.png", xlabel="path parameter s")
    assert figures[-1].axes[0].get_xlabel() == "path parameter s"
    plot.trajectory(ref, tmp_path / "q.png", robot=arm)
    assert figures[-1].legends  # the limits: see tests/viewer/test_figures.py
