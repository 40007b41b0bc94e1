"""The compiled search (private): RRTConnect (Kuffner and LaValle, ICRA 2000) and path shortcutting in
machine code (numba), on the sphere checker's own compiled test of a motion
(:mod:`manip.collision._sphere_kernel`'s ``motion_from``: ``motion_free`` with the caller's work
arrays and edge work, built once per call of a kernel here, given the ends' clearances where known, and
returning the configurations it checked; njit called from njit: no Python between two checks).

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
(from each vertex of the path found, the farthest later vertex a free motion reaches), then one pass of
corner cuts (at each vertex, the points at a fraction of the segments before and after it joined in its
place, the largest fraction of a few first). A motion certified free costs checks in proportion to its
length over its clearance, one that collides two or three (the rake finds it at once), and motions
certified on the way are cut again later (a corner cut drops the ends of the segments it joins; on
the benchmark's paths the rounds of shortcuts before this spent 318 checks for a result whose own
segments certify in 124). So the pass runs lazily: a motion is first
probed at three points (the middle first); a sample in collision rejects it, all three clear by a
margin (a few edge inflations) take it uncertified, and only in between is it certified at once.
Then the path's segments are certified in order; one that is not free is recorded (as every motion
certified is, free or not) and the pass runs again avoiding it (no motion holding it is taken; one on
a segment certified free costs nothing), up to a few times, after which the same pass certifies each
motion as it is taken. Every segment of the result lies on one that ``motion_free`` certified (a
point counts as on a segment within 1e-10 in every coordinate: a cut's rounding, outside the proof
but far inside the checker's threshold slack, SLACK = 1e-5 m, which 1e-10 rad moves a point of the
Panda by about 3e-10 m).

Ends near an obstacle: the bound grows every sphere by up to ``world.delta`` on a motion, so a start or
goal whose sphere clearance is below that would never be left. The motions from a root of a tree, and
the shortcutting's motions from the start or to the goal (the first and last segment of its paths),
are checked on ``fine``: the same world at a smaller delta (as exact, more configurations per motion).

numba compiles the kernels on their first call (a few seconds) and caches the machine code on disk.
numba keys the cache of this file by this file and the argument types, not by
:mod:`manip.collision._sphere_kernel` whose check it links in; ``manip._util.kernelcache.drop_stale``
(at the end of this file) drops the cache when that module's source changes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .._util.kernelcache import drop_stale
from ..collision._sphere_kernel import UNKNOWN, motion_from, new_edge_work, new_scratch, rows

RUNNING, FOUND, BUDGET, FULL = 0, 1, 2, 3  #: the search's status (counters[STATUS])
CHECKS, ITERATIONS, STATUS, TREE, LINK0, LINK1 = 0, 1, 2, 3, 4, 5  #: the slots of ``counters``
N_COUNTERS = 6
SIZE0, SIZE1 = 0, 1  # slots of ``sizes``
_TRAPPED, _ADVANCED, _REACHED = 0, 1, 2

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)

_PROBES = np.array([0.5, 0.25, 0.75])  # where a shortcut is probed first (fractions of it, the middle first)
_ON = 1e-10  # [rad or m] a point this close to a segment lies on it (rounding of a cut's points)
_FREE, _FREE_FINE, _BAD = 0, 1, 2  # a recorded segment: certified on the world, on fine only, not free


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
    qa, qb, scratch, edges = work
    for i in range(joints.shape[0]):
        qa[joints[i]] = xa[i]
        qb[joints[i]] = xb[i]
    free, n, _, _ = motion_from(qa, qb, UNKNOWN, UNKNOWN, world, scratch, edges)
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
    edges = new_edge_work(world)
    work = (qfull.copy(), qfull.copy(), new_scratch(world), edges)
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
def _on(p, a, b) -> bool:
    """p lies on the segment a-b: within :data:`_ON` of it in every coordinate, between its ends."""
    k = p.shape[0]
    for j in range(k):  # the segment's box first: most records are far, and left at one coordinate
        if p[j] < min(a[j], b[j]) - _ON or p[j] > max(a[j], b[j]) + _ON:
            return False
    dd, t = 0.0, 0.0
    for j in range(k):
        e = b[j] - a[j]
        dd += e * e
        t += (p[j] - a[j]) * e
    t = 0.0 if dd <= 0.0 else t / dd
    if t < -1e-12 or t > 1.0 + 1e-12:
        return False
    for j in range(k):
        if abs(a[j] + t * (b[j] - a[j]) - p[j]) > _ON:
            return False
    return True


@njit(cache=True, nogil=True)
def _known(memo, pa, pb, near) -> int:
    """1 if the segment pa-pb lies on one certified free (on ``world``; or on ``fine`` when ``near``,
    the segment then checked on fine too), -1 if it holds one found not free, else 0."""
    S, kinds, count = memo[0], memo[1], memo[2]
    n = count[0]
    for r in range(n):
        if kinds[r] != _BAD and (near or kinds[r] == _FREE) and _on(pa, S[r, 0], S[r, 1]) and _on(pb, S[r, 0], S[r, 1]):
            return 1
    for r in range(n):
        if kinds[r] == _BAD and _on(S[r, 0], pa, pb) and _on(S[r, 1], pa, pb):
            return -1
    return 0


@njit(cache=True, nogil=True)
def _remember(memo, pa, pb, kind) -> None:
    """The segment pa-pb recorded as ``kind`` (_FREE, _FREE_FINE, _BAD); nothing once the store is full
    (it is sized for every motion the budget allows: see :func:`shortcut`)."""
    S, kinds, count = memo[0], memo[1], memo[2]
    n = count[0]
    if n < S.shape[0]:
        S[n, 0] = pa
        S[n, 1] = pb
        kinds[n] = kind
        count[0] = n + 1


@njit(cache=True, nogil=True)
def _edge(world, fine, work, joints, P0, pa, pb, memo, counters, limit, lazy, margin) -> bool:
    """Whether the motion pa -> pb is taken (module doc): a segment on a certified one yes, one holding
    a segment found not free no, nothing checked once counters[CHECKS] reaches ``limit``. Otherwise,
    when ``lazy``, the probe first (:data:`_PROBES`): a sample in collision rejects it, all clear by
    ``margin`` edge inflations accepts it (certified later); else (or in between) the motion test.
    Every answer but a lazy acceptance is recorded. A motion from the start ``P0[0]`` or to the goal
    ``P0[-1]`` is checked on ``fine`` (the first and last segment of every path made from P0's points)."""
    k = pa.shape[0]
    near = True
    for j in range(k):
        near = near and pa[j] == P0[0, j]
    if not near:
        near = True
        for j in range(k):
            near = near and pb[j] == P0[-1, j]
    known = _known(memo, pa, pb, near)
    if known != 0:
        return known > 0
    if counters[CHECKS] >= limit:
        return False
    w = fine if near else world
    if lazy:
        Q, out = memo[3], memo[4]
        m = Q.shape[0]
        for i in range(m):
            for j in range(k):
                Q[i, joints[j]] = pa[j] + _PROBES[i] * (pb[j] - pa[j])
        clear = w.threshold + max(margin, 0.0) * w.delta
        done = rows(Q, -m, w, work[2], clear + 1e-12, w.threshold, out)
        counters[CHECKS] += done
        if not out[done - 1] > w.threshold:  # a sample in collision: the motion is not free
            _remember(memo, pa, pb, _BAD)
            return False
        passed = True
        for i in range(m):
            passed = passed and out[i] > clear
        if passed:
            return True
    free = _motion(pa, pb, work, joints, w, counters)
    if not free:
        _remember(memo, pa, pb, _BAD)
    else:
        _remember(memo, pa, pb, _FREE_FINE if near and fine.delta < world.delta else _FREE)
    return free


@njit(cache=True, nogil=True)
def _reduce(world, fine, work, joints, P0, memo, counters, limit, lazy, margin):
    """Greedy vertex reduction of P0: from each kept vertex, the farthest later vertex taken by
    :func:`_edge` (the next one otherwise: its segment is P0's, certified). Returns the kept waypoints."""
    m = P0.shape[0]
    keep = np.empty(m, dtype=np.int64)
    keep[0] = 0
    n, i = 1, keep[0]  # not the literal 0: numba would compile a second version of the loop for it
    while i < m - 1:
        j = m - 1
        while j > i + 1 and not _edge(world, fine, work, joints, P0, P0[i], P0[j], memo, counters, limit, lazy, margin):
            j -= 1
        keep[n] = j
        n += 1
        i = j
    out = np.empty((n, P0.shape[1]))
    for r in range(n):
        out[r] = P0[keep[r]]
    return out


@njit(cache=True, nogil=True)
def _length(W) -> float:
    total = 0.0
    for r in range(1, W.shape[0]):
        total += np.sqrt(((W[r] - W[r - 1]) ** 2).sum())
    return total


@njit(cache=True, nogil=True)
def _cut_corners(world, fine, work, joints, P0, W, cuts, memo, counters, limit, lazy, margin):
    """One pass of corner cuts: at each interior vertex v (in order), the points pa and pb at the
    fraction c of the segments before and after it from v, joined in its place by the first motion
    of ``cuts`` (largest first) that :func:`_edge` takes; the corner kept when none is. The segment
    before v may already start at the previous corner's cut (its pb)."""
    m, k = W.shape
    out = np.empty((2 * m, k))
    out[0] = W[0]
    n = 1
    pa, pb = np.empty(k), np.empty(k)
    for i in range(1, m - 1):
        prev = out[n - 1]
        cut = False
        for c in cuts:
            for j in range(k):
                pa[j] = W[i, j] + c * (prev[j] - W[i, j])
                pb[j] = W[i, j] + c * (W[i + 1, j] - W[i, j])
            if _edge(world, fine, work, joints, P0, pa, pb, memo, counters, limit, lazy, margin):
                cut = True
                break
        if cut:
            out[n] = pa
            out[n + 1] = pb
            n += 2
        else:
            out[n] = W[i]
            n += 1
    out[n] = W[m - 1]
    return _dedupe(out[: n + 1])


@njit(cache=True, nogil=True)
def _shorten(world, fine, work, joints, P0, cuts, memo, counters, limit, lazy, margin):
    """The reduction of P0, then one pass of corner cuts on it."""
    P = _reduce(world, fine, work, joints, P0, memo, counters, limit, lazy, margin)
    if P.shape[0] >= 3:
        P = _cut_corners(world, fine, work, joints, P0, P, cuts, memo, counters, limit, lazy, margin)
    return P


@njit(cache=True, nogil=True)
def _certified(world, fine, work, joints, P0, P, memo, counters, limit, never, margin) -> bool:
    """Every segment of P certified free (on one already, or by the motion test now), in order, up to
    the first that is not (recorded, so that the next :func:`_shorten` does not take it)."""
    for r in range(P.shape[0] - 1):
        if not _edge(world, fine, work, joints, P0, P[r], P[r + 1], memo, counters, limit, never, margin):
            return False
    return True


@njit(cache=True, nogil=True)
def shortcut(world, fine, qfull, joints, W, budget, counters, cuts, margin, attempts):
    """The polyline W [m, k] (a path found: every segment certified free) shortened within ``budget``
    checks (see the module doc): up to ``attempts`` lazy passes (reduction and corner cuts on probes,
    then the result certified segment by segment), else the same pass with every motion certified as
    it is taken. ``cuts``: the corner cuts' fractions, largest first; ``margin``: the probe's
    clearance, in edge inflations (``world.delta``), for a motion to be certified only at the end.
    Every segment of the result lies on one certified free by ``motion_free``."""
    work = (qfull.copy(), qfull.copy(), new_scratch(world), new_edge_work(world))
    limit = counters[CHECKS] + budget
    P0 = _dedupe(W)
    m, k = P0.shape
    # every motion checked costs at least one check: the budget bounds the segments recorded
    tries = (attempts + 1) * (m * m + 2 * m * (cuts.shape[0] + 1))
    cap = m + max(0, min(budget, tries)) + 1
    S, kinds, count = np.empty((cap, 2, k)), np.empty(cap, np.int64), np.zeros(1, np.int64)
    Q = np.empty((_PROBES.shape[0], qfull.shape[0]))
    for i in range(Q.shape[0]):
        Q[i] = qfull
    memo = (S, kinds, count, Q, np.empty(_PROBES.shape[0]))
    ends_fine = fine.delta < world.delta
    for r in range(m - 1):  # the search's edges: those from a root (the start, a goal) on fine
        _remember(memo, P0[r], P0[r + 1], _FREE_FINE if ends_fine and (r == 0 or r == m - 2) else _FREE)
    lazy = attempts > 0
    never = counters.shape[0] < 0  # False as a run-time value: a literal would compile _edge once more
    for _ in range(attempts):
        P = _shorten(world, fine, work, joints, P0, cuts, memo, counters, limit, lazy, margin)
        if _certified(world, fine, work, joints, P0, P, memo, counters, limit, never, margin):
            return P
    return _shorten(world, fine, work, joints, P0, cuts, memo, counters, limit, never, margin)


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
drop_stale(rrt_connect, __file__, [motion_from, new_edge_work, new_scratch, rows])
