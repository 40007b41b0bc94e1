"""Sentinel finiteness tests of a Robot's fast paths (private; see dynamics.py).

For each fast call, one entry of its result that a NaN or inf in any input entry always reaches
(tau[0] of a serial arm's RNEA): the fast path tests that entry alone for finiteness. Found once per
Robot, by probing every input entry.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .dynamics import FAST_PATH_ERRORS


def sentinel(call, states: list[list[np.ndarray]]) -> int | None:
    """The flat index of one entry of ``call(*inputs)``'s result that is non-finite whenever any
    single entry of the inputs is NaN, +inf or -inf, at every one of ``states`` (lists of inputs);
    None when no entry is (a tree whose branches share no joint, or an input entry that reaches no
    result, as a gripper's fingers do not reach the pose of its hand).

    A fast path may then test that one entry for finiteness instead of every input (0.05 us against
    0.2 us). IEEE arithmetic carries NaN and inf through every operation (0 * NaN is NaN), so which
    result entries an input entry reaches is fixed by the operations, not by the values, in code
    without data-dependent branches (Pinocchio's algorithms); trying several states guards that
    assumption. A bad entry on which ``call`` raises needs no sentinel: the fast path falls back then.
    """
    reach = None
    for hit in _hits(call, states):
        if hit is None:
            return None
        reach = hit if reach is None else reach & hit
        if not reach.any():
            return None
    return None if reach is None else int(np.flatnonzero(reach)[0])


def reaches(call, states: list[list[np.ndarray]]) -> bool:
    """True when a NaN, +inf or -inf in any single entry of the inputs makes some entry of
    ``call(*inputs)``'s result non-finite, at every one of ``states`` (as :func:`sentinel`, whose entry
    need not be the same one): a fast path that tests its whole result exactly then needs no test of
    its inputs. False when some input entry reaches nothing (a tree's joint nothing hangs from, at rest)."""
    for hit in _hits(call, states):
        if hit is None or not hit.any():
            return False
    return True


def _hits(call, states: list[list[np.ndarray]]):
    """For each state and each bad value of each input entry, the mask of the result's non-finite
    entries (flat); None first when the result at a state itself is not finite. An entry on which
    ``call`` raises is skipped: the fast path falls back then."""
    for inputs in states:
        if not np.isfinite(np.asarray(call(*inputs), dtype=float)).all():
            yield None
            return
        for p, x in enumerate(inputs):
            for i in range(x.size):
                for bad in (np.nan, np.inf, -np.inf):
                    args = list(inputs)
                    args[p] = x.copy()
                    args[p][i] = bad
                    try:
                        hit = ~np.isfinite(np.asarray(call(*args), dtype=float).ravel())
                    except FAST_PATH_ERRORS:  # a call that refuses the entry as the fast path would: safe
                        continue
                    yield hit


def find(model: pin.Model, data: pin.Data, ee: int) -> dict[str, int | None]:
    """The sentinel of each fast path of a Robot, by name (None: the path sums instead): the end
    effector ``ee``'s pose and world Jacobian, gravity, Coriolis (with a bound on v), NLE and RNEA (ABA
    sums its whole result: an overflow of its accelerations need not reach any one entry). The mass matrix
    has none (M does not depend on the first joint's q: the whole robot turns with it). They depend
    on the model's joints and tree only, not on its numbers (2-12 ms for an arm, 42 ms for the 62
    coordinates of romeo)."""
    m, d, nv = model, data, model.nv
    rng = np.random.default_rng(0)
    states = [
        [pin.integrate(m, pin.neutral(m), rng.uniform(-1, 1, nv)), rng.uniform(-1, 1, nv), rng.uniform(-1, 1, nv)]
        for _ in range(2)
    ]

    def probe(call, n):  # call(model, data, the first n of q, v, a/tau)
        return sentinel(lambda *x: call(m, d, *x), [s[:n] for s in states])

    def pose(m, d, q):
        pin.forwardKinematics(m, d, q)
        return pin.updateFramePlacement(m, d, ee).homogeneous

    def jacobian(m, d, q):
        return pin.computeFrameJacobian(m, d, q, ee, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)

    return {
        "fk": probe(pose, 1),
        "jacobian": probe(jacobian, 1) if nv > 1 else None,  # nv = 1: Pinocchio returns J 1-D
        "gravity": probe(pin.computeGeneralizedGravity, 1),
        "coriolis": probe(pin.computeCoriolisMatrix, 2),  # with a bound on v (see RobotDynamics.coriolis)
        "nle": probe(pin.nonLinearEffects, 2),
        "rnea": probe(pin.rnea, 3),
    }
