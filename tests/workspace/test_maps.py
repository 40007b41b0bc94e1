"""Reachability maps (course notes, chapter 4) and batch work on Dask (issue 19).

References: the notes' two-link arm reaches the ring |l1 - l2| <= r <= l1 + l2, with two solutions
(elbow up, elbow down) inside and one on the boundary; l1 = l2 gives the disc; joint limits shrink
it (theta2 in [0, 90] deg with l1 = l2 = 1 leaves sqrt(2) <= r <= 2: r^2 = 2 + 2 cos theta2).
"""

from __future__ import annotations

import math
import os
import signal
import threading
import time

import numpy as np
import pytest

from manip import DHJoint, DHTable, Robot, control, ik, kinematics, sim, workspace
from manip import trajectory as tr
from manip.collision import Scene
from manip.distributed import MAX_BUILT, built
from manip.distributed import runner as _parallel
from manip.errors import ArgumentError, FileError, RobotError, ShapeError, SizeLimitError
from manip.spatial import transform
from manip.workspace import ReachabilityMap, strategies
from manip.workspace.strategies import Method


def _two_link(l1, l2, limits2=(-math.pi, math.pi)):
    table = DHTable(
        (DHJoint("revolute", a=l1, limits=(-math.pi, math.pi)), DHJoint("revolute", a=l2, limits=limits2)),
        name=f"two_link_{l1}_{l2}",
    )
    return Robot.from_dh(table)


def _radii(m):
    return np.hypot(m.centers[:, 0], m.centers[:, 1])


def test_two_link_ring_has_two_branches_inside_and_one_on_its_boundary():
    m = workspace.reachability_map(_two_link(1.0, 0.5), resolution=0.05, progress=False)
    r = _radii(m)
    eps = 1e-9
    assert m.task == "planar-position" and m.orientations == 1
    assert np.array_equal(m.reachability > 0, (r >= 0.5 - eps) & (r <= 1.5 + eps))
    inside = (r > 0.5 + eps) & (r < 1.5 - eps)
    boundary = (np.abs(r - 1.5) < eps) | (np.abs(r - 0.5) < eps)
    assert boundary.sum() >= 8  # (1.5, 0), (0.9, 1.2), (0.3, 0.4), ... are voxel centres
    assert (m.branches[inside] == 2).all() and (m.branches[boundary] == 1).all()
    assert (m.branches[m.reachability == 0] == 0).all()
    # the ring's area, pi (1.5^2 - 0.5^2) = 2 pi, to the grid's resolution
    assert abs(m.reachable_volume - 2 * math.pi) < 0.1
    # manipulability of the two-link arm: |l1 l2 sin theta2|, zero on the boundary
    assert np.allclose(m.manipulability[boundary], 0.0, atol=1e-6)


def test_equal_links_reach_the_disc_and_limits_shrink_it():
    m = workspace.reachability_map(_two_link(1.0, 1.0), resolution=0.1, progress=False)
    r = _radii(m)
    assert np.array_equal(m.reachability > 0, r <= 2 + 1e-9)
    assert m.branches[m.lookup([0.0, 0.0, 0.0])][0] == -1  # the base point: every theta1 reaches it
    limited = workspace.reachability_map(_two_link(1.0, 1.0, (0.0, math.pi / 2)), resolution=0.1, progress=False)
    assert np.array_equal(limited.reachability > 0, (r >= math.sqrt(2) - 1e-9) & (r <= 2 + 1e-9))


def test_a_planar_arm_of_three_joints_maps_orientations_about_z():
    """planar3 (l = 1, 0.8, 0.5): the tool at r with orientation u needs its wrist point p - 0.5 u in
    the first two links' ring 0.2 <= |w| <= 1.8, with |w|^2 = r^2 + 0.25 - r cos(angle of u to p).
    For 0.7 <= r <= 1.3 every orientation works (dexterous); for r > 2.1 only those within 47 deg of
    the outward direction (at most 2 of 8 spaced 45 deg apart); beyond 2.3 none."""
    m = workspace.reachability_map(Robot.load("planar3"), resolution=0.1, orientations=8, progress=False)
    assert m.task == "planar" and m.orientations == 8
    r = _radii(m)
    assert (m.reachability[(r >= 0.75) & (r <= 1.25)] == 1.0).all()
    near_edge = (r > 2.1) & (r <= 2.3)
    assert near_edge.any() and (m.reachability[near_edge] <= 0.25).all()
    assert (m.reachability[r > 2.3 + 1e-9] == 0).all()
    assert 0 < m.dexterous_volume < m.reachable_volume


def test_puma_map_counts_the_closed_form_branches_voxel_by_voxel():
    """The Puma's map uses its closed form (8 branches): redo voxels by the scalar ik.analytic."""
    puma = Robot.load("puma560")
    m = workspace.reachability_map(puma, resolution=0.3, orientations=6, progress=False)
    assert m.task == "pose" and m.orientations == 6
    R = workspace.so3(6)
    rng = np.random.default_rng(1)
    for k in rng.choice(np.flatnonzero(m.reachability > 0), 12, replace=False):
        counts = []
        for Rk in R:
            try:
                sols = ik.analytic(puma.table, transform(Rk, m.centers[k]))
            except ValueError:  # Unreachable
                sols = []
            counts.append(sum(s.within_limits for s in sols))
        assert m.reachability[k] == np.mean(np.array(counts) > 0) and m.branches[k] == max(counts)
    assert 0 < m.dexterous_volume <= m.reachable_volume and m.branches.max() == 8
    assert np.isnan(m.manipulability[m.reachability == 0]).all()
    assert (m.manipulability[m.reachability > 0] >= 0).all()


def test_a_numerical_map_is_verified_pose_by_pose():
    """The Panda has no closed form: its map's reached orientations are batch-IK solutions verified
    by FK, a lower bound of what IK reaches with more restarts."""
    panda = Robot.load("panda")
    m = workspace.reachability_map(panda, resolution=0.35, orientations=4, progress=False)
    assert m.task == "pose" and (m.branches == -1).all()
    k = int(np.argmax(m.reachability))
    hits = sum(ik.solve(panda, transform(Rk, m.centers[k])).success for Rk in workspace.so3(4))
    assert hits >= round(m.reachability[k] * 4) > 0


def test_batch_closed_form_equals_the_scalar_one_and_pinocchio():
    puma = Robot.load("puma560")
    Q = puma.random_q(5, 400)
    Ts = np.array([puma.fk(q) for q in Q])
    batch = ik.analytic_batch(puma.table, Ts)
    assert batch.q.shape == (400, 8, 6) and (batch.count(within_limits=False) == 8).all()
    for i in range(0, 400, 20):
        scalar = ik.analytic(puma.table, Ts[i])
        mine = [batch.q[i, b] for b in np.flatnonzero(batch.valid[i])]
        assert len(scalar) == len(mine) and all(np.allclose(s.q, q, atol=1e-9) for s, q in zip(scalar, mine))
    for i, b in np.argwhere(batch.valid)[::37]:  # independently: Pinocchio's FK of the URDF
        assert np.abs(puma.fk(batch.q[i, b]) - Ts[i]).max() < 1e-9
    for i in range(10):  # the configuration each target came from is one of its branches (mod 2 pi)
        gaps = [np.abs(np.remainder(q - Q[i] + np.pi, 2 * np.pi) - np.pi).max() for q in batch.q[i][batch.valid[i]]]
        assert min(gaps) < 1e-7
    with pytest.raises(ValueError, match="PUMA family"):
        ik.analytic_batch(Robot.load("stanford").table, Ts[:2])


def test_a_scene_removes_reach(tmp_path):
    robot = _two_link(1.0, 1.0)
    scene = Scene(robot)
    scene.add_box("wall", [0.1, 4.0, 0.2], transform(p=[1.2, 0.0, 0.0]))
    free = workspace.reachability_map(robot, resolution=0.1, progress=False)
    blocked = workspace.reachability_map(robot, resolution=0.1, scene=scene, progress=False)
    assert blocked.reachable_volume < free.reachable_volume
    assert blocked.reachability[blocked.lookup([1.6, 0.0, 0.0])][0] == 0  # behind the wall


def test_map_saves_loads_and_looks_up(tmp_path):
    m = workspace.reachability_map(_two_link(1.0, 0.5), resolution=0.1, progress=False)
    path = tmp_path / "map.npz"
    m.save(path)
    back = ReachabilityMap.load(path)
    for name in ("centers", "reachability", "branches", "manipulability", "origin"):
        assert np.array_equal(getattr(back, name), getattr(m, name), equal_nan=True)
    assert (back.shape, back.robot, back.task, back.resolution, back.seed) == (m.shape, m.robot, m.task, 0.1, 0)
    idx = back.lookup([[1.0, 0.0, 0.0], [9.0, 0.0, 0.0], [1.0, 0.0, 0.5]])
    assert idx[0] >= 0 and np.allclose(back.centers[idx[0]], [1.0, 0.0, 0.0]) and idx[1] == idx[2] == -1
    with pytest.raises(FileError):
        m.save(path)  # exists: force=False
    (tmp_path / "bad.npz").write_bytes(b"not a map")
    with pytest.raises(FileError):
        ReachabilityMap.load(tmp_path / "bad.npz")
    with pytest.raises(ValueError):
        back.reachability[0] = 0.5


def test_bad_map_arguments_are_named():
    robot = _two_link(1.0, 0.5)
    for kwargs, arg in (
        ({"resolution": 0.0}, "resolution"),
        ({"orientations": 0}, "orientations"),
        ({"chunk_targets": 0}, "chunk_targets"),
    ):
        with pytest.raises(ArgumentError) as info:  # out of range: an ArgumentError (a ValueError)
            workspace.reachability_map(Robot.load("planar3"), progress=False, **kwargs)
        assert info.value.argument == arg and f"{arg} = " in str(info.value)
    with pytest.raises(ArgumentError):
        workspace.reachability_map(robot, resolution=-0.1, progress=False)
    with pytest.raises(ShapeError):  # NaN or not a number: a ShapeError
        workspace.reachability_map(robot, resolution=float("nan"), progress=False)
    with pytest.raises(ArgumentError, match="bounds"):
        workspace.reachability_map(robot, bounds=[[1, 1, 1], [0, 0, 0]], progress=False)
    with pytest.raises(SizeLimitError):  # a grid of 10^12 voxels is refused before anything is allocated
        workspace.reachability_map(robot, resolution=1e-6, progress=False)


def test_the_map_tasks_are_the_shared_task_vocabulary():
    assert set(workspace.TASKS) == set(kinematics.TASKS) - {"orientation"}  # a map is of positions
    tasks = {workspace.task_of(Robot.load(name)) for name in ("planar2", "planar3", "puma560", "elbow")}
    assert tasks == set(workspace.TASKS)


def test_one_table_chooses_how_a_map_is_solved():
    one = np.eye(3)[None]
    expected = {
        "planar2": Method.TWO_LINK,
        "puma560": Method.CLOSED_FORM,
        "planar3": Method.BATCH_IK,
        "stanford": Method.BATCH_IK,
        "elbow": Method.BATCH_IK,
    }
    for name, method in expected.items():
        robot = Robot.load(name)
        job = strategies.choose(robot, workspace.task_of(robot), robot.ee, one, 4)
        assert job.method is method and job.method.closed_form == (method is not Method.BATCH_IK)
        assert (job.arm is not None) == (method is Method.TWO_LINK)
    puma = Robot.load("puma560")
    assert strategies.choose(Robot(puma.model), "pose", "tool", one, 4).method is Method.BATCH_IK  # no DH table
    assert set(strategies.SOLVERS) == set(Method)


def test_map_manipulability_is_the_notes_measure():
    """The two-link arm's manipulability |det J| = l1 l2 |sin theta2| (notes, chapter 5), with
    cos theta2 = (r^2 - l1^2 - l2^2) / (2 l1 l2), at every voxel it reaches."""
    m = workspace.reachability_map(_two_link(1.0, 0.5), resolution=0.1, progress=False)
    r = _radii(m)
    reached = m.reachability > 0
    c2 = np.clip((r[reached] ** 2 - 1.25) / 1.0, -1.0, 1.0)
    assert np.allclose(m.manipulability[reached], 0.5 * np.sqrt(1.0 - c2**2), atol=1e-9)
    assert np.isnan(m.manipulability[~reached]).all()


def test_in_process_maps_run_on_the_live_robot_even_without_a_spec():
    """A Robot built from a bare pin.Model (no URDF text, no DH table: nothing to send to a worker)
    maps in process, equal to the map of the robot it was made from; only a client needs its spec,
    and that is refused (before any cluster starts) with the RobotError that says so."""
    panda = Robot.load("panda")
    bare = Robot(panda.model, ee=panda.ee)
    options = dict(resolution=0.35, orientations=4, progress=False)
    here, loaded = workspace.reachability_map(bare, **options), workspace.reachability_map(panda, **options)
    for name in ("centers", "reachability", "branches", "manipulability"):
        assert np.array_equal(getattr(here, name), getattr(loaded, name), equal_nan=True)
    assert here.reachable_volume > 0
    with pytest.raises(RobotError, match="cannot be sent to workers"):
        workspace.reachability_map(bare, client="local", **options)
    with pytest.raises(RobotError, match="cannot be sent to workers"):
        ik.solve_batch(bare, panda.fk(panda.neutral())[None], client="local", progress=False)
    with pytest.raises(RobotError, match="cannot be sent to workers"):
        workspace.sample(bare, 10, client="local")


def test_monte_carlo_runs_in_process_on_a_robot_without_a_spec():
    puma = Robot.load("puma560")
    bare = Robot(puma.model, ee=puma.ee)
    ref = tr.quintic(puma.table.configurations["qz"], puma.table.configurations["qn"], 0.2)

    def controller(robot):
        return control.ComputedTorque(robot, 100.0, 20.0, ref)

    exact = sim.monte_carlo(bare, controller, 2, 0.2, 1e-3, ref(0.0)[0], mass_error=0.0, progress=False)
    nominal = sim.simulate(bare, controller(bare), 0.2, 1e-3, ref(0.0)[0])
    assert np.allclose(exact.peak_error, np.abs(nominal.tracking_error).max())  # no error: the nominal run
    with pytest.raises(RobotError, match="cannot be sent to workers"):
        sim.monte_carlo(bare, controller, 2, 0.2, 1e-3, ref(0.0)[0], client="local", progress=False)


def test_so3_orientations_are_spread_evenly():
    R = workspace.so3(200)
    # the largest gap: every random rotation has a grid rotation within ~50 deg (the covering radius
    # of 200 evenly spread rotations is about 37 deg; random sets of 200 leave ~60-70 deg gaps)
    rng = np.random.default_rng(0)
    from manip.spatial import quat_to_rot

    probes = [quat_to_rot(q / np.linalg.norm(q)) for q in rng.standard_normal((300, 4))]
    worst = max(min(np.arccos(np.clip((np.trace(P.T @ Rk) - 1) / 2, -1, 1)) for Rk in R) for P in probes)
    assert np.degrees(worst) < 50
    assert len({tuple(np.round(x, 9).ravel()) for x in R}) == 200


# ---------------------------------------------------------------------------------------- Dask


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with _parallel.local_cluster(2) as c, distributed.Client(c) as client:
        yield c, client


def test_local_cluster_is_loopback_only(cluster):
    """Every socket the scheduler (in this process) and the workers listen on is 127.0.0.1's (Dask's
    default dashboard would listen on 0.0.0.0:8787)."""
    import psutil

    c, client = cluster
    assert client.scheduler_info()["address"].startswith("tcp://127.0.0.1:")
    assert all(w.startswith("tcp://127.0.0.1:") for w in client.scheduler_info()["workers"])
    pids = [os.getpid(), *client.run(os.getpid).values()]
    listening = [
        s.laddr
        for pid in pids
        for s in psutil.Process(pid).net_connections(kind="inet")
        if s.status == psutil.CONN_LISTEN
    ]
    assert listening and all(addr.ip == "127.0.0.1" for addr in listening), listening


def test_cluster_results_equal_in_process_ones_even_when_a_worker_dies(cluster):
    c, client = cluster
    puma = Robot.load("puma560")
    here = workspace.reachability_map(puma, resolution=0.3, orientations=6, progress=False, chunk_targets=120)
    box = {}

    def run():
        box["map"] = workspace.reachability_map(
            puma, resolution=0.3, orientations=6, client=client, progress=False, chunk_targets=120
        )

    thread = threading.Thread(target=run)
    thread.start()
    deadline = time.monotonic() + 60
    while not any(client.processing().values()) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)  # some chunks are done, others on the worker we kill
    assert thread.is_alive()  # the run is not over
    nanny = next(iter(c.workers.values()))
    before = set(client.scheduler_info()["workers"])
    os.kill(nanny.process.process.pid, signal.SIGKILL)  # the nanny starts a new worker; Dask reruns the lost chunks
    thread.join(timeout=300)
    assert set(client.scheduler_info()["workers"]) != before  # a worker was lost (and replaced)
    assert not thread.is_alive()
    there = box["map"]
    for name in ("reachability", "branches", "manipulability"):
        assert np.array_equal(getattr(there, name), getattr(here, name), equal_nan=True)


def test_batch_ik_and_sampling_on_the_cluster(cluster):
    _, client = cluster
    puma = Robot.load("puma560")
    Ts = np.array([puma.fk(q) for q in puma.random_q(3, 300)])
    from manip.ik.numerical.batch import CHUNK_TARGETS

    there = ik.solve_batch(puma, Ts, client=client, progress=False)
    here = ik.solve_batch(puma, Ts, progress=False, seed=_parallel.chunk_seed(0, 0))  # one chunk: 300 < CHUNK_TARGETS
    assert len(Ts) < CHUNK_TARGETS
    assert np.array_equal(there.q, here.q) and there.success_rate == here.success_rate == 1.0
    P_here = workspace.sample(puma, 500, seed=4)
    P_there = workspace.sample(puma, 500, seed=4, client=client)
    assert np.array_equal(P_here, P_there)


def test_monte_carlo_over_model_errors(cluster):
    _, client = cluster
    puma = Robot.load("puma560")
    ref = tr.quintic(puma.table.configurations["qz"], puma.table.configurations["qn"], 0.5)

    def controller(robot):
        return control.ComputedTorque(robot, 100.0, 20.0, ref)

    exact = sim.monte_carlo(puma, controller, 2, 0.5, 1e-3, ref(0.0)[0], mass_error=0.0, progress=False)
    nominal = sim.simulate(puma, controller(puma), 0.5, 1e-3, ref(0.0)[0])
    assert np.allclose(exact.peak_error, np.abs(nominal.tracking_error).max())  # no error: the nominal run
    here = sim.monte_carlo(puma, controller, 6, 0.5, 1e-3, ref(0.0)[0], mass_error=0.3, payload=3.0, progress=False)
    there = sim.monte_carlo(
        puma, controller, 6, 0.5, 1e-3, ref(0.0)[0], mass_error=0.3, payload=3.0, client=client, progress=False
    )
    assert np.array_equal(here.peak_error, there.peak_error) and np.array_equal(here.mass_scale, there.mass_scale)
    assert (here.peak_error > exact.peak_error.max()).all()  # a model error shows in the tracking
    assert ((here.payload >= 0) & (here.payload <= 3.0)).all() and not here.diverged.any()
    with pytest.raises(TypeError):
        sim.monte_carlo(puma, "not callable", 2, 0.5, 1e-3, ref(0.0)[0])


def test_robots_travel_as_specs_and_are_built_once_per_process():
    puma = Robot.load("puma560")
    spec = puma.spec()
    assert spec.build() is spec.build() is Robot.load("puma560").spec().build()  # keyed by content
    assert np.allclose(spec.build().fk(puma.neutral()), puma.fk(puma.neutral()))
    panda = Robot.load("panda")
    assert np.allclose(panda.spec().build().fk(panda.neutral()), panda.fk(panda.neutral()))
    import pinocchio as pin

    with pytest.raises(RobotError):
        Robot(pin.buildSampleModelManipulator()).spec()


def _never():
    raise AssertionError("built again: the cache missed")


def test_robot_and_scene_specs_share_one_bounded_build_cache():
    puma = Robot.load("puma560")
    scene = Scene(puma)
    scene.add_box("box", [0.2, 0.2, 0.2], transform(p=[0.6, 0.0, 0.3]))
    spec = scene.spec()
    rebuilt = spec.build()
    assert rebuilt is not scene and rebuilt is spec.build() is built(spec.key, _never)
    assert rebuilt.robot is puma.spec().build() is built(puma.spec().key, _never)  # one cache for both
    q = puma.neutral()
    assert list(rebuilt.obstacles) == ["box"] and rebuilt.in_collision(q) == scene.in_collision(q)
    first = built("a test's first object", object)
    for k in range(MAX_BUILT):  # bounded: the oldest goes first
        built(f"a test's object {k}", object)
    assert built("a test's first object", object) is not first


def test_plots_and_the_viewer_show_a_map(tmp_path):
    from manip.viewer import Viewer, plot

    m = workspace.reachability_map(Robot.load("planar3"), resolution=0.2, orientations=4, progress=False)
    png = plot.reachability(m, tmp_path / "map.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    spatial = workspace.reachability_map(Robot.load("puma560"), resolution=0.4, orientations=2, progress=False)
    assert plot.reachability(spatial, tmp_path / "xz.png", plane="xz", offset=0.0).stat().st_size > 10_000
    with pytest.raises(ValueError, match="plane"):
        plot.reachability(spatial, tmp_path / "x.png", plane="ab")
    with Viewer(Robot.load("planar3"), verbose=False) as viewer:
        bare = viewer.save_html(tmp_path / "bare.html").stat().st_size
        n = viewer.show_map(m)
        page = viewer.save_html(tmp_path / "map.html")
    assert n == int((m.reachability > 0).sum()) > 100
    assert page.stat().st_size > bare
    # the page carries the points: 3 positions and 3 colours of 4 bytes each (compressed in the page)
    from manip.viewer import page as _page

    cloud = [c for c in _page.commands(page.read_text()) if b"maps/reachability" in c]
    assert len(cloud) == 1 and len(cloud[0]) > n * 24


def test_the_workspace_command_writes_the_map_its_plots_and_a_page(tmp_path, capsys):
    from manip import cli

    out = tmp_path / "ws"
    assert cli.main(["workspace", "planar2", "--resolution", "0.2", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "planar-position task" in text and "reachable 12." in text  # pi 2^2 = 12.57 m^2 at 0.2 m voxels
    m = ReachabilityMap.load(out / "planar2_reachability.npz")
    assert m.robot == "planar2" and m.resolution == 0.2
    assert (out / "planar2_reachability_xy.png").stat().st_size > 10_000
    assert (out / "planar2_reachability.html").stat().st_size > 100_000
    assert cli.main(["workspace", "planar2", "--resolution", "0.2", "--out", str(out)]) == 2  # no --force
    assert "exists" in capsys.readouterr().err
    assert cli.main(["workspace", "planar2", "--resolution", "-1", "--out", str(tmp_path / "o")]) == 2
