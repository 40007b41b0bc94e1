"""The compiled search (private): RRTConnect (Kuffner and LaValle, ICRA 2000) and path shortcutting in
machine code (numba), on the sphere checker's own compiled test of a motion
(:mod:`manip.collision._sphere_kernel`'s ``motion_with``: ``motion_free`` with the caller's work
arrays and the world's edge tables, computed once per call, and the configurations it checked; njit
called from njit: no Python between two checks).

The search runs over the planned joints only (``joints``: indices into q), the others held at the
values of ``qfull`` (the start's). Two trees grow in ``nodes [2, cap, k]`` / ``parent [2, cap]``: tree 0
from the start, tree 1 from every goal state at once (the goal set: its roots are the goals, parent -1).
One iteration samples x uniformly in the box [lo, hi], EXTENDs one tree a step of at most ``step``
towards x (the new node kept if the motion to it is free for every configuration between, its ends
included, by the checker's bound), then CONNECTs the other tree to the new node (repeated extensions
until it is reached or blocked); then the trees swap roles. A connection ends the search. Each node
keeps its sphere clearance (``clear``: found when it was checked, as a motion's end or start): a
motion from it, or one that reaches it, does not check it again, and its clearance certifies the
stretch near it (bound (4) of the sphere kernel): most motions start at a node (an extension, each
step of a connection) and a connection ends at one.

The state lives in arrays the caller owns (the trees and their clearances, ``counters``, the random
state ``rng``), so that the search can run in chunks of iterations with the clock read in Python
between them (numba has no clock): the chunks do not change the search, which depends on the seed
alone (a splitmix64 stream, not numba's global generator), and a check budget ends it at the first
iteration past it.

Shortcutting (:func:`shortcut`), within a budget of configurations checked: greedy vertex reduction
(from each vertex, the farthest later vertex that a free motion reaches; a segment of the path is never
checked again), then rounds of a few random shortcuts between two points of the path and local corner
cuts (a point on each segment next to a vertex, joined in its place), each round ending with the greedy
pass, until a round shortens the path by less than a given fraction. A shortcut's new segment is
checked, the rest of the path was. Every segment of the result was certified free by ``motion_free``.

Ends near an obstacle: the bound grows every sphere by up to ``world.delta`` on a motion, so a start or
goal whose sphere clearance is below that would never be left. The motions from a root of a tree, and
the simplification's motions on the first or last segment, are checked on ``fine``: the same world at
a smaller delta (as exact, more configurations per motion).

numba compiles the kernels on their first call (a few seconds) and caches the machine code on disk.
numba keys the cache of this file by this file and the argument types, not by
:mod:`manip.collision._sphere_kernel` whose check it links in; ``manip._util.kernelcache.drop_stale``
(at the end of this file) drops the cache when that module's source changes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .._util.kernelcache import drop_stale
from ..collision._sphere_kernel import UNKNOWN, edge_tables, motion_from, motion_with, new_edge_work, new_scratch

RUNNING, FOUND, BUDGET, FULL = 0, 1, 2, 3  #: the search's status (counters[STATUS])
CHECKS, ITERATIONS, STATUS, TREE, LINK0, LINK1 = 0, 1, 2, 3, 4, 5  #: the slots of ``counters``
N_COUNTERS = 6
SIZE0, SIZE1 = 0, 1  # slots of ``sizes``
_TRAPPED, _ADVANCED, _REACHED = 0, 1, 2

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)


@njit(cache=True, nogil=True)
def uniform(rng) -> float:
    """A float in [0, 1) from the splitmix64 stream whose state is ``rng [1] uint64`` (advanced)."""
    rng[0] += _GOLDEN
    z = rng[0]
    z = (z ^ (z >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    z = z ^ (z >> _S31)
    return float(z >> _S11) * (1.0 / 9007199254740992.0)


@njit(cache=True, nogil=True)
def _motion(xa, xb, work, joints, world, counters) -> bool:
    """Every configuration of the straight motion xa -> xb (planned joints; the others as in work's
    qa, qb) is free, its ends included; the configurations checked counted in counters[CHECKS]."""
    qa, qb, scratch, tables = work
    for i in range(joints.shape[0]):
        qa[joints[i]] = xa[i]
        qb[joints[i]] = xb[i]
    free, n = motion_with(qa, qb, world, scratch, tables)
    counters[CHECKS] += max(n, 1)
    return free


@njit(cache=True, nogil=True)
def _motion_from(xa, xb, ca, cb, work, edges, joints, world, counters):
    """:func:`_motion` given clearances ca of xa and cb of xb (``UNKNOWN`` if none; the sphere
    kernel's ``motion_from``, on its edge work ``edges``): (free, a clearance of xa, one of xb)."""
    qa, qb, scratch, _ = work
    for i in range(joints.shape[0]):
        qa[joints[i]] = xa[i]
        qb[joints[i]] = xb[i]
    free, n, ca, cb = motion_from(qa, qb, ca, cb, world, scratch, edges)
    counters[CHECKS] += max(n, 1)
    return free, ca, cb


@njit(cache=True, nogil=True)
def _nearest(nodes, t, n, x) -> int:
    """Index of the node of tree t (its first n) nearest to x (Euclidean, joint space)."""
    best, best_d = 0, np.inf
    k = x.shape[0]
    for i in range(n):
        d = 0.0
        for j in range(k):
            e = nodes[t, i, j] - x[j]
            d += e * e
            if d >= best_d:
                break
        if d < best_d:
            best, best_d = i, d
    return best


@njit(cache=True, nogil=True)
def _extend(world, fine, work, edges, joints, nodes, parent, clear, sizes, t, x, cx, step, counters):
    """(_TRAPPED / _ADVANCED / _REACHED, the new node's index or -1): tree t grown a step towards x
    (cx: a clearance of x, ``UNKNOWN`` if none; the motion from a root, the start or a goal, checked on
    ``fine``: see :func:`rrt_connect`); the nodes' clearances in ``clear`` kept up."""
    n = sizes[t]
    near = _nearest(nodes, t, n, x)
    k = x.shape[0]
    d = 0.0
    for j in range(k):
        d += (x[j] - nodes[t, near, j]) ** 2
    d = np.sqrt(d)
    reached = d <= step
    f = 1.0 if reached else step / d
    for j in range(k):
        nodes[t, n, j] = x[j] if reached else nodes[t, near, j] + f * (x[j] - nodes[t, near, j])
    new = nodes[t, n]
    edge_world = fine if parent[t, near] < 0 else world
    free, c_near, c_new = _motion_from(
        nodes[t, near], new, clear[t, near], cx if reached else UNKNOWN, work, edges, joints, edge_world, counters
    )
    clear[t, near] = c_near
    if not free:
        return _TRAPPED, -1
    parent[t, n] = near
    clear[t, n] = c_new
    sizes[t] = n + 1
    return (_REACHED if reached else _ADVANCED), n


@njit(cache=True, nogil=True)
def rrt_connect(
    world, fine, qfull, joints, lo, hi, step, nodes, parent, clear, sizes, rng, counters, max_checks, iterations,
    reserve,
):  # fmt: skip
    """Run up to ``iterations`` RRTConnect iterations on the state given (see the module doc).

    Args:
        world: the sphere checker's arrays.  fine: the same with a smaller edge inflation (``delta``),
            for the motions from a root: a start or goal closer to an obstacle than ``world.delta``
            leaves it only on motions whose spheres grow less than that clearance.
        qfull [nq]: the configuration whose other joints stay.
        joints [k] int64: the planned joints.  lo, hi [k]: the box sampled.  step: the extension [rad or m].
        nodes [2, cap, k], parent [2, cap] int64, sizes [2] int64: the trees (roots set by the caller).
        clear [2, cap]: each node's sphere clearance as far as known (the caller sets the roots', or
            ``UNKNOWN``; the search keeps them up): a motion's start or end whose clearance is known is
            not checked again, and certifies the cells near it (bound (4) of the sphere kernel).
        rng [1] uint64: the random state.  counters [N_COUNTERS] int64: checks, iterations, status,
            the tree extended next, and the two nodes joined once FOUND.
        max_checks: the check budget (the search stops at the first iteration past it).
        reserve: free slots each tree must have for an iteration to start (else FULL: the caller
            grows the arrays and calls again; no state is consumed).

    Returns:
        the status (also in counters[STATUS]): RUNNING after ``iterations`` iterations, FOUND, BUDGET, FULL.
    """
    k = joints.shape[0]
    work = (qfull.copy(), qfull.copy(), new_scratch(world), edge_tables(world))
    edges = new_edge_work(world)
    x = np.empty(k)
    cap = nodes.shape[1]
    for _ in range(iterations):
        if counters[CHECKS] >= max_checks:
            counters[STATUS] = BUDGET
            return BUDGET
        if sizes[0] + reserve > cap or sizes[1] + reserve > cap:
            counters[STATUS] = FULL
            return FULL
        counters[ITERATIONS] += 1
        a = counters[TREE]
        b = 1 - a
        counters[TREE] = b
        for j in range(k):
            x[j] = lo[j] + uniform(rng) * (hi[j] - lo[j])
        status, i_new = _extend(
            world, fine, work, edges, joints, nodes, parent, clear, sizes, a, x, UNKNOWN, step, counters
        )
        if status == _TRAPPED:
            continue
        target = nodes[a, i_new].copy()
        status = _ADVANCED
        i_b = -1
        while status == _ADVANCED and sizes[b] < cap:
            status, i_b = _extend(
                world,
                fine,
                work,
                edges,
                joints,
                nodes,
                parent,
                clear,
                sizes,
                b,
                target,
                clear[a, i_new],
                step,
                counters,
            )
        if status == _REACHED:
            counters[LINK0] = i_new if a == 0 else i_b
            counters[LINK1] = i_b if a == 0 else i_new
            counters[STATUS] = FOUND
            return FOUND
    counters[STATUS] = RUNNING
    return RUNNING


@njit(cache=True, nogil=True)
def path_of(nodes, parent, link0, link1):
    """(waypoints [m, k] from the start to a goal, the goal's index): tree 0's branch to ``link0``,
    then tree 1's from ``link1`` (the same configuration, not repeated) to its root."""
    n0, i = 0, link0
    while i >= 0:
        n0 += 1
        i = parent[0, i]
    n1, i = 0, parent[1, link1]
    root = link1
    while i >= 0:
        n1 += 1
        root = i
        i = parent[1, i]
    k = nodes.shape[2]
    W = np.empty((n0 + n1, k))
    i = link0
    for r in range(n0 - 1, -1, -1):
        W[r] = nodes[0, i]
        i = parent[0, i]
    i = parent[1, link1]
    for r in range(n0, n0 + n1):
        W[r] = nodes[1, i]
        i = parent[1, i]
    return W, root


@njit(cache=True, nogil=True)
def _edge(world, fine, work, joints, W, i, j, pa, pb, counters) -> bool:
    """The motion pa -> pb between points of segments i and j of the polyline W is free: checked on
    ``fine`` where it touches the first or the last segment (next to the start or a goal)."""
    near_end = i == 0 or j >= W.shape[0] - 2
    return _motion(pa, pb, work, joints, fine if near_end else world, counters)


@njit(cache=True, nogil=True)
def _reduce(world, fine, work, joints, W, counters, limit):
    """Greedy vertex reduction: from each kept vertex, the farthest later vertex a free motion reaches
    (the next one otherwise: its segment is already certified, not checked again); no check once
    counters[CHECKS] reaches ``limit`` (the vertices left kept). Returns the kept waypoints."""
    m = W.shape[0]
    keep = np.empty(m, dtype=np.int64)
    keep[0] = 0
    n, i = 1, keep[0]  # not the literal 0: numba would compile _edge again for it
    while i < m - 1:
        j = m - 1
        while j > i + 1 and (
            counters[CHECKS] >= limit or not _edge(world, fine, work, joints, W, i, j - 1, W[i], W[j], counters)
        ):
            j -= 1
        keep[n] = j
        n += 1
        i = j
    out = np.empty((n, W.shape[1]))
    for r in range(n):
        out[r] = W[keep[r]]
    return out


@njit(cache=True, nogil=True)
def _length(W) -> float:
    total = 0.0
    for r in range(1, W.shape[0]):
        total += np.sqrt(((W[r] - W[r - 1]) ** 2).sum())
    return total


@njit(cache=True, nogil=True)
def _cut_corners(world, fine, work, joints, W, rng, counters, limit):
    """One round of corner cuts: at each interior vertex i (in order), a point pa on the segment
    before it and pb on the one after, at random fractions of them from the vertex, joined by a free
    motion in place of the corner (P[i - 1] -> pa and pb -> P[i + 1] are parts of certified
    segments); the corner kept when the motion is not free. Local, so short and often free."""
    m, k = W.shape
    out = np.empty((2 * m, k))
    out[0] = W[0]
    n = 1
    pa, pb = np.empty(k), np.empty(k)
    for i in range(1, m - 1):
        u, v = uniform(rng), uniform(rng)
        prev = out[n - 1]  # the corner cut at i - 1 may have moved the segment's start onto it
        for j in range(k):
            pa[j] = W[i, j] + u * (prev[j] - W[i, j])
            pb[j] = W[i, j] + v * (W[i + 1, j] - W[i, j])
        if counters[CHECKS] < limit and _edge(world, fine, work, joints, W, i - 1, i, pa, pb, counters):
            out[n] = pa
            out[n + 1] = pb
            n += 2
        else:
            out[n] = W[i]
            n += 1
    out[n] = W[m - 1]
    return _dedupe(out[: n + 1])


@njit(cache=True, nogil=True)
def _point_at(W, cum, s, out):
    """The point at arc length s of the polyline W (cumulative lengths ``cum``) into out; its segment."""
    m = W.shape[0]
    seg = 0
    while seg < m - 2 and cum[seg + 1] < s:
        seg += 1
    length = cum[seg + 1] - cum[seg]
    f = 0.0 if length <= 0.0 else min(1.0, max(0.0, (s - cum[seg]) / length))
    for j in range(W.shape[1]):
        out[j] = W[seg, j] + f * (W[seg + 1, j] - W[seg, j])
    return seg


@njit(cache=True, nogil=True)
def _cumulative(W):
    cum = np.zeros(W.shape[0])
    for r in range(1, W.shape[0]):
        cum[r] = cum[r - 1] + np.sqrt(((W[r] - W[r - 1]) ** 2).sum())
    return cum


@njit(cache=True, nogil=True)
def _random_shortcut(world, fine, work, joints, W, rng, counters, limit):
    """One random shortcut: two points at random arc lengths, joined by a free motion if they are on
    different segments (the path between replaced); W itself when the motion is not free."""
    m, k = W.shape
    cum = _cumulative(W)
    if m < 3 or cum[-1] <= 0.0 or counters[CHECKS] >= limit:
        return W
    s1, s2 = uniform(rng) * cum[-1], uniform(rng) * cum[-1]
    if s1 > s2:
        s1, s2 = s2, s1
    pa, pb = np.empty(k), np.empty(k)
    ia, ib = _point_at(W, cum, s1, pa), _point_at(W, cum, s2, pb)
    if ib <= ia:  # on one segment: nothing to cut
        return W
    if not _edge(world, fine, work, joints, W, ia, ib, pa, pb, counters):
        return W
    out = np.empty((ia + 1 + 2 + (m - ib - 1), k))
    out[: ia + 1] = W[: ia + 1]
    out[ia + 1] = pa
    out[ia + 2] = pb
    out[ia + 3 :] = W[ib + 1 :]
    return _dedupe(out)


@njit(cache=True, nogil=True)
def shortcut(world, fine, qfull, joints, W, budget, rng, counters, rounds, gain, randoms):
    """The polyline W [m, k] shortened (see the module doc) within ``budget`` checks: the greedy
    reduction, then rounds of corner cuts (``randoms`` random shortcuts each, then the reduction
    again) until a round shortens the path by less than the fraction ``gain`` or ``rounds`` ran.
    Every segment of the result is certified free (checked by ``motion_free``, or a part of a segment
    that was)."""
    work = (qfull.copy(), qfull.copy(), new_scratch(world), edge_tables(world))
    limit = counters[CHECKS] + budget
    P = _reduce(world, fine, work, joints, _dedupe(W), counters, limit)
    length = _length(P)
    for _ in range(rounds):
        if counters[CHECKS] >= limit or P.shape[0] < 3:
            break
        for _ in range(randoms):
            P = _random_shortcut(world, fine, work, joints, P, rng, counters, limit)
        P = _cut_corners(world, fine, work, joints, P, rng, counters, limit)
        P = _reduce(world, fine, work, joints, P, counters, limit)
        before, length = length, _length(P)
        if length > (1.0 - gain) * before:
            break
    return P


@njit(cache=True, nogil=True)
def _dedupe(W):
    """W without consecutive repeated waypoints (a shortcut's end may fall on a vertex); its ends kept."""
    m = W.shape[0]
    keep = np.empty(m, dtype=np.int64)
    keep[0] = 0
    n = 1
    for r in range(1, m):
        if np.abs(W[r] - W[keep[n - 1]]).max() > 1e-12:
            keep[n] = r
            n += 1
        elif r == m - 1:
            if n == 1:  # the whole path one point: keep both ends
                keep[n] = r
                n += 1
            else:
                keep[n - 1] = r  # the end itself, not the copy before it
    out = np.empty((n, W.shape[1]))
    for r in range(n):
        out[r] = W[keep[r]]
    return out


# numba's cache of this file does not see a change of the kernels it compiles in: drop it then.
drop_stale(rrt_connect, __file__, [edge_tables, motion_from, motion_with, new_edge_work, new_scratch])
