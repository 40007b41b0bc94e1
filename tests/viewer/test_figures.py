"""Every figure manip writes reads right, checked on the matplotlib objects (not pixels): no title over
another artist, no line hidden by another of the same colour and style, units on the axes, a legend
wherever several curves share an axes; the trajectory figure's limits, via points and note; the
reachability slice's title clear of its colour bar and its floor."""

from types import SimpleNamespace

import numpy as np
import pytest

from manip import Robot, control, sim, workspace
from manip import trajectory as tr
from manip.viewer import plot, voxels

# axes whose quantity has no unit (the manipulability measure's unit depends on the robot)
UNITLESS = ("manipulability",)


@pytest.fixture(scope="module")
def puma_map():
    return workspace.reachability_map(Robot.load("puma560"), resolution=0.4, orientations=2, progress=False)


@pytest.fixture
def figures(monkeypatch):
    """The figures the plot functions make, laid out (drawn once, as savefig would) and not written:
    these tests read the matplotlib objects (tests/viewer/test_plot.py checks the files)."""
    made = []
    plt = plot._plt()

    def keep(fig, path):
        fig.canvas.draw()
        fig.test_renderer = fig.canvas.get_renderer()  # kept: closing the figure drops its Agg canvas
        made.append(fig)
        plt.close(fig)
        return path

    monkeypatch.setattr(plot, "_save", keep)
    return made


def _boxes_overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _data_lines(ax):
    return [ln for ln in ax.get_lines() if ln.get_gid() is None and len(ln.get_xdata()) > 1]


def check_reads_well(fig):
    """The rules every figure keeps; returns the list of broken ones (empty: it reads well)."""
    r = getattr(fig, "test_renderer", None) or fig.canvas.get_renderer()
    broken = []
    plots = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    titles = [t for ax in plots for t in (ax.title, ax._left_title) if t.get_text()]
    if fig._suptitle is not None:
        titles.append(fig._suptitle)
    for title in titles:
        box = title.get_window_extent(r)
        for ax in fig.axes:
            if _boxes_overlap(box, ax.get_window_extent(r)):
                broken.append(f"title {title.get_text()!r} over the axes {ax.get_label() or ax.get_ylabel()!r}")
        for legend in fig.legends + [ax.get_legend() for ax in plots if ax.get_legend()]:
            if _boxes_overlap(box, legend.get_window_extent(r)):
                broken.append(f"title {title.get_text()!r} over a legend")
    for ax in plots:
        shown = [ln for ln in _data_lines(ax)]
        styles = [(str(ln.get_color()), str(ln.get_linestyle()), str(ln._unscaled_dash_pattern)) for ln in shown]
        if len(set(styles)) < len(styles):
            broken.append(f"two lines alike in {ax.get_ylabel()!r}")
        low, high = ax.get_ylim()
        for ln in shown:  # a curve on the frame's edge (a force of 0 on an axis from 0) is hidden by it
            y = np.asarray(ln.get_ydata(), dtype=float)
            if ax.get_yscale() == "linear" and len(y) and (np.all(y == low) or np.all(y == high)):
                broken.append(f"{ln.get_label()!r} lies on the edge of {ax.get_ylabel()!r}")
        for i, a in enumerate(shown):  # a curve drawn exactly over another must let it show (its dashes)
            for b in shown[:i]:
                same = np.array_equal(a.get_xydata(), b.get_xydata())
                if same and a._unscaled_dash_pattern == b._unscaled_dash_pattern:
                    broken.append(f"{a.get_label()!r} hides {b.get_label()!r} in {ax.get_ylabel()!r}")
        labels = [ax.get_ylabel()] + ([ax.get_zlabel()] if hasattr(ax, "get_zlabel") else [])
        shared = [o for o in plots if ax.get_shared_x_axes().joined(ax, o)]  # a shared x: labelled once
        labels.append(next((o.get_xlabel() for o in shared if o.get_xlabel()), ax.get_xlabel()))
        for label in labels:
            if ax.has_data() and ("[" not in label and not label.startswith(UNITLESS)):
                broken.append(f"an axis label without a unit: {label!r}")
        if len(shown) > 1 and ax.get_legend() is None and not fig.legends and not ax.collections:
            broken.append(f"{len(shown)} curves and no legend in {ax.get_ylabel()!r}")
    return broken


def test_every_figure_reads_well(tmp_path, figures, puma_map):
    puma, arm = Robot.load("puma560"), Robot.load("planar2")
    q = puma.table.configurations
    plot.trajectory(tr.quintic(q["qz"], q["qn"], 2.0), tmp_path / "traj.png", robot=puma, dt=0.01)
    ref = tr.quintic([0.0, 0.0], [0.5, -0.5], 0.5)
    runs = {
        "PD": sim.simulate(arm, control.PD(200.0, 30.0, ref), 0.5, 2e-3, [0.0, 0.0]),
        "computed torque": sim.simulate(arm, control.ComputedTorque(arm, 100.0, 20.0, ref), 0.5, 2e-3, [0.0, 0.0]),
    }
    plot.tracking(runs, tmp_path / "tracking.png")
    t = np.linspace(0, 2, 401)
    plot.step_response(t, control.step_response(0.6, 8.0, t), 1.0, tmp_path / "step.png")
    plot.workspace(workspace.sample(arm, 300, seed=0), tmp_path / "ws2d.png")
    plot.workspace(workspace.sample(puma, 300, seed=0), tmp_path / "ws3d.png")
    plot.manipulability(t, 1 + np.sin(t), tmp_path / "w.png")
    plot.reachability(puma_map, tmp_path / "xz.png", floor=0.0)
    plot.reachability(puma_map, tmp_path / "xy.png", plane="xy", offset=0.6)
    runs = {  # the parts of a contact SimResult that the force figure reads
        name: SimpleNamespace(t=t, contact=SimpleNamespace(normal_force=10.0 + k * np.sin(t)))
        for k, name in enumerate(("force control", "impedance"))
    }
    runs["position only"] = SimpleNamespace(t=t, contact=SimpleNamespace(normal_force=0.0 * t))  # never touches
    errors = {name: (1e-3 * np.cos(t), 1e-3 * np.sin(t) * k) for k, name in enumerate(runs)}
    plot.contact_forces(runs, 10.0, tmp_path / "force.png", errors)
    assert len(figures) == 9
    for fig in figures:
        assert check_reads_well(fig) == [], fig.get_suptitle() or fig.axes[0].get_title()


def test_the_checker_sees_the_old_defects(figures):
    """The rules can fail: a title over a colour bar, two joints alike, a unit missing."""
    plt = plot._plt()
    fig, ax = plt.subplots(figsize=(7, 6))  # the slice as it was: an equal-aspect image, a taller bar
    im = ax.imshow(np.zeros((20, 22)), extent=(-1.1, 1.1, -0.25, 1.75))
    fig.colorbar(im, ax=ax, label="reachability index (10 orientation(s) per voxel)")
    ax.set_title("puma560: reachability, pose task, 0.1 m voxels at y = 0 m")
    ax.plot([0, 1], [0, 1], "C0-")
    ax.plot([0, 1], [1, 0], "C0-")
    ax.plot([0, 1], [0.5, 0.5], "C1-", label="j2")  # the old trajectory figure: j5 solid over j2
    ax.plot([0, 1], [0.5, 0.5], "C4-", label="j5")
    ax.plot([0, 1], [-0.25, -0.25], "C2--", label="no contact")  # on the bottom edge (the old force figure)
    ax.set_ylim(-0.25, 1.75)
    ax.set_xlabel("x")
    fig.canvas.draw()
    broken = " | ".join(check_reads_well(fig))
    plt.close(fig)
    assert "over the axes '<colorbar>'" in broken and "two lines alike" in broken and "without a unit" in broken
    assert "'j5' hides 'j2'" in broken and "'no contact' lies on the edge" in broken


def test_trajectory_figure(tmp_path, figures):
    """Every joint has its own colour and style (the Puma's j5 equals j2 from qz to qn: said in the
    legend); a limit is drawn only for a joint that comes within 10 % of it (counted here from the
    samples); via points and the note are shown."""
    puma = Robot.load("puma560")
    q = puma.table.configurations
    P = np.clip(np.array([q["qz"], q["qn"], q["qs"]]), puma.lower, puma.upper)
    traj = tr.via_points(P, [0.0, 1.0, 2.0], velocities="spline")
    plot.trajectory(traj, tmp_path / "t.png", robot=puma, dt=0.01, via=[1.0], note="the pulses are the blends")
    fig = figures[-1]
    lines = [ln for ln in fig.axes[0].get_lines() if ln.get_gid() is None]
    assert len(lines) == puma.nq
    assert len({(ln.get_color(), str(ln.get_linestyle()), str(ln._unscaled_dash_pattern)) for ln in lines}) == puma.nq
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "j5 (= j2, on it)" in labels and "via point" in labels
    t, Q, QD, _ = traj.sample(0.01)
    span = puma.upper - puma.lower
    near = ((Q.min(axis=0) < puma.lower + 0.1 * span).sum() + (Q.max(axis=0) > puma.upper - 0.1 * span).sum()) + (
        (QD.min(axis=0) < -0.9 * puma.velocity_limit).sum() + (QD.max(axis=0) > 0.9 * puma.velocity_limit).sum()
    )
    drawn = sum(ln.get_gid() == "limit" for ax in fig.axes for ln in ax.get_lines())
    assert drawn == near
    assert sum(ln.get_gid() == "via" for ax in fig.axes for ln in ax.get_lines()) == 3
    assert fig.axes[2].get_title(loc="left") == "the pulses are the blends"
    assert check_reads_well(fig) == []


def test_trajectory_limits_drawn_only_near(tmp_path, figures):
    """A slow move far from every limit draws none; a move to within 5 % of a position limit draws
    exactly that one, in its joint's colour."""
    arm = Robot.load("planar2")
    plot.trajectory(tr.quintic([0.0, 0.0], [0.1, -0.1], 5.0), tmp_path / "a.png", robot=arm, dt=0.05)
    assert not [ln for ax in figures[-1].axes for ln in ax.get_lines() if ln.get_gid() == "limit"]
    goal = arm.upper[0] - 0.05 * (arm.upper[0] - arm.lower[0])
    plot.trajectory(tr.quintic([0.0, 0.0], [goal, 0.0], 50.0), tmp_path / "b.png", robot=arm, dt=0.5)
    fig = figures[-1]
    limits = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == "limit"]
    assert len(limits) == 1 and limits[0].get_ydata()[0] == pytest.approx(arm.upper[0])
    assert limits[0].get_color() == fig.axes[0].get_lines()[0].get_color()


def test_reachability_slice_layout_and_floor(tmp_path, figures, puma_map):
    m = puma_map
    plot.reachability(m, tmp_path / "xz.png", floor=0.0)
    fig = figures[-1]
    r = fig.test_renderer
    bar = next(ax for ax in fig.axes if ax.get_label() == "<colorbar>")
    assert not _boxes_overlap(fig._suptitle.get_window_extent(r), bar.get_window_extent(r))
    assert [ln.get_ydata()[0] for ln in fig.axes[0].get_lines() if ln.get_gid() == "floor"] == [0.0]
    plot.reachability(m, tmp_path / "xy.png", plane="xy", offset=0.6, floor=0.0)  # no floor line in a level slice
    assert not [ln for ln in figures[-1].axes[0].get_lines() if ln.get_gid() == "floor"]


def test_floor_height_is_the_base(tmp_path):
    """The floor is where the base link stands: z = 0 for the course robots, also for a DH table
    lifted by its base transform (its URDF root stays at the world origin, the lift drawn as a post
    from it); the lowest frame fixed to the world counts."""
    from manip import DHTable

    assert voxels.floor_height(Robot.load("puma560")) == 0.0
    d = Robot.load("planar2").table.to_dict()
    d["base"] = {"xyz": [0.0, 0.0, 0.7], "rpy": [0.0, 0.0, 0.0]}
    lifted = Robot.from_dh(DHTable.from_dict(d))
    fixed = [f.placement.translation[2] for f in list(lifted.model.frames)[1:] if f.parentJoint == 0]
    assert sorted(set(np.round(fixed, 9))) == [0.0, 0.7]  # the root at 0, link0 (DH frame 0) at 0.7
    assert voxels.floor_height(lifted) == 0.0
