"""The sphere kernel's edge advancement as its module doc states it (bounds (3) and (4), the rounds of
samples), written again in Python with every sample checked alone by ``check``: the reference of
``motion_from``'s schedule (tests/collision/test_sphere_advance.py, test_edge_rounds.py)."""

from __future__ import annotations

import math

from manip.collision import _sphere_kernel as K


def advance_one_by_one(a, b, w, scratch, ca=K.UNKNOWN, cb=K.UNKNOWN):
    """(free, checks, clearance of a, clearance of b) of the documented advancement: the cells the
    ends' clearances certify (i + 1/2 < (c - thr) n / R from that end), then rounds: the end and the
    start (those not certified) and FIRST_TEETH samples spread over the cells between; then each range
    of cells left (oldest first, at most CHUNK samples a round) gets k samples at the middles of k equal
    parts, k = ceil(cells / (2 e + 1)) (e the mean reach of the samples beside it), at most MAX_TEETH;
    a round's clearances capped where its widest part is covered; a sample of clearance d covers the
    cells within m < (d - thr) n / R of it."""
    n, R = K._inflate(a, b, w, scratch, K.edge_tables(w))
    thr = w.threshold
    if n == 0:
        return False, 0, ca, cb

    def ratio(c):
        return (c - thr) * (n / R) * (1 - 1e-9) if R > 0 else math.inf

    def reach(d):  # the largest integer m < ratio
        x = ratio(d)
        return n if x >= n else max(math.ceil(x) - 1, 0)

    def from_end(c):  # the largest integer i with i + 1/2 < ratio, -1 if none
        if not c > thr:
            return -1
        x = ratio(c) - 0.5
        return n if x >= n else (math.ceil(x) - 1 if x > 0 else -1)

    s0, e0 = from_end(ca), from_end(cb)
    ca, cb = max(ca, cb - R), max(cb, ca - R)
    if s0 + e0 >= n - 1:
        return True, 0, ca, cb
    count = 0

    def check(cells, wide):
        nonlocal count
        cap = thr + max(R * wide / n, 1e-12)
        out = []
        for g in cells:
            out.append(K.check(a + (g / n) * (b - a), w, scratch, cap, thr))
            count += 1
            if not out[-1] > thr:
                return None
        return out

    ends = ([n] if e0 < 0 else []) + ([0] if s0 < 0 else [])
    last = n - e0 - 1 if e0 >= 0 else n - 1
    span = last - s0
    teeth = max(min(K.FIRST_TEETH, span, K.CHUNK - len(ends)), 1 if not ends else 0)
    between = [s0 + 1 + ((2 * j + 1) * span) // (2 * teeth) for j in range(teeth)]
    out = check(ends + between, n + 1)
    if out is None:
        return False, count, ca, cb
    got = dict(zip(ends + between, out))
    if e0 < 0:
        cb = max(cb, got[n])
        e0 = reach(got[n])
    if s0 < 0:
        ca = max(ca, got[0])
        s0 = reach(got[0])
    queue = []  # (lo, hi, reach on the left, reach on the right)

    def leftovers(lo, hi, rl, rr, samples):
        """The ranges of [lo, hi] the samples (cell, reach), in order, leave uncovered."""
        prev, pr = lo - 1, rl
        for g, r in samples:
            if prev + 1 <= g - r - 1:
                queue.append((prev + 1, g - r - 1, pr, r))
            prev, pr = max(prev, g + r), r
        if prev + 1 <= hi:
            queue.append((prev + 1, hi, pr, rr))

    leftovers(s0 + 1, n - e0 - 1, s0, e0, [(g, reach(got[g])) for g in between])
    while queue:
        picks, room = [], K.CHUNK
        while queue and room > 0:
            lo, hi, rl, rr = queue.pop(0)
            x, y = (rl if rl >= 0 else rr), (rr if rr >= 0 else rl)
            e = max((x + y) // 2, 0)
            cells = hi - lo + 1
            k = max(min(-(-cells // (2 * e + 1)), K.MAX_TEETH, room), 1)
            parts = [(lo + (j * cells) // k, lo + ((j + 1) * cells) // k - 1) for j in range(k)]
            picks.append(((lo, hi, rl, rr), [((p + q) // 2, p, q) for p, q in parts]))
            room -= k
        cells = [g for _, teeth in picks for g, _, _ in teeth]
        wide = max(max(g - p + 1, q - g + 1) for _, teeth in picks for g, p, q in teeth)
        out = check(cells, wide)
        if out is None:
            return False, count, ca, cb
        got = dict(zip(cells, out))
        for (lo, hi, rl, rr), teeth in picks:
            leftovers(lo, hi, rl, rr, [(g, reach(got[g])) for g, _, _ in teeth])
    return True, count, ca, cb
