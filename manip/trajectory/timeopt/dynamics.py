"""The robot's rigid-body dynamics as the compiled RNEA reads it (:mod:`manip.trajectory._rnea_kernel`):
the model's joints, placements, inertias, armature and gravity packed into arrays once per model
state, and the two batched evaluations the retiming needs, :meth:`CompiledDynamics.path_terms` (the
torque constraint's coefficients) and :meth:`CompiledDynamics.piece_peaks` (a timed trajectory's peak
ratios), with RNEA itself (:meth:`CompiledDynamics.__call__`) for the tests and other callers.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: Pinocchio's 1-DoF joints the compiled RNEA takes: (kind, axis or None for the model's own)
_JOINTS = {
    "JointModelRX": (0, (1.0, 0.0, 0.0)),
    "JointModelRY": (0, (0.0, 1.0, 0.0)),
    "JointModelRZ": (0, (0.0, 0.0, 1.0)),
    "JointModelRevoluteUnaligned": (0, None),
    "JointModelPX": (1, (1.0, 0.0, 0.0)),
    "JointModelPY": (1, (0.0, 1.0, 0.0)),
    "JointModelPZ": (1, (0.0, 0.0, 1.0)),
    "JointModelPrismaticUnaligned": (1, None),
}


class CompiledDynamics:
    """The compiled RNEA of one Pinocchio model as it is now (its arrays are copies: build a new one
    after editing the model). :meth:`of` returns None for a model it cannot express (a joint other than
    a revolute or prismatic one, nq != nv, an axis whose length is not 1, an angular part of gravity),
    which Pinocchio then evaluates."""

    def __init__(self, arrays: tuple, nv: int):
        self._arrays, self.nv = arrays, nv

    @classmethod
    def of(cls, model) -> CompiledDynamics | None:
        J = model.njoints - 1
        if J < 1 or model.nq != model.nv or model.nv != J:
            return None
        kind, axis = np.zeros(J, dtype=np.int64), np.zeros((J, 3))
        parent, idx = np.zeros(J, dtype=np.int64), np.zeros(J, dtype=np.int64)
        Rp, pp, mass, lever, Ic = (
            np.zeros((J, 3, 3)),
            np.zeros((J, 3)),
            np.zeros(J),
            np.zeros((J, 3)),
            np.zeros((J, 3, 3)),
        )
        for j in range(J):
            jm = model.joints[j + 1]
            known = _JOINTS.get(jm.shortname())
            if known is None or jm.nq != 1 or jm.nv != 1:
                return None
            kind[j] = known[0]
            a = np.asarray(jm.extract().axis if known[1] is None else known[1], dtype=float)
            if not abs(float(np.linalg.norm(a)) - 1.0) <= 1e-12:
                return None  # Pinocchio uses an unaligned axis as given, a length other than 1 included
            axis[j] = a
            parent[j], idx[j] = model.parents[j + 1] - 1, jm.idx_v
            M, inertia = model.jointPlacements[j + 1], model.inertias[j + 1]
            Rp[j], pp[j] = M.rotation, M.translation
            mass[j], lever[j], Ic[j] = inertia.mass, inertia.lever, inertia.inertia
        armature = np.array(model.armature, dtype=float)
        if np.any(np.asarray(model.gravity.angular) != 0.0):
            return None  # Pinocchio's RNEA takes the whole spatial gravity; the kernel its linear part
        gravity = np.array(model.gravity.linear, dtype=float)
        return cls((parent, kind, axis, Rp, pp, mass, lever, Ic, armature, idx, gravity), model.nv)

    def __call__(self, Q: np.ndarray, QD: np.ndarray, QDD: np.ndarray) -> np.ndarray:
        """[N x nv]: RNEA's tau of each row (friction excluded), as :class:`~.ratios.BatchDynamics`."""
        Q, QD, QDD = (np.ascontiguousarray(X, dtype=float).reshape(-1, self.nv) for X in (Q, QD, QDD))
        from .._rnea_kernel import rnea

        return _call(rnea, *self._arrays, Q, QD, QDD)

    def path_terms(self, P: np.ndarray, PS: np.ndarray, PSS: np.ndarray) -> tuple[np.ndarray, ...]:
        """(a, b, c) [N x nv] of the path at N points (q, q', q'' [N x nv]): tau = a sdd + b sd^2 + c,
        a = M q', b = M q'' + C(q, q') q', c = g(q)."""
        P, PS, PSS = (np.ascontiguousarray(X, dtype=float) for X in (P, PS, PSS))
        from .._rnea_kernel import path_terms

        return _call(path_terms, *self._arrays, P, PS, PSS)

    def piece_peaks(self, breaks, coeffs, fractions, vlim, alim=None, tlim=None) -> np.ndarray | None:
        """[3]: (peak |qd| / vlim, peak |qdd| / alim, peak |tau| / tlim; 0.0 for a limit not given)
        at the ``fractions`` of each piece of a piecewise polynomial (breaks [K + 1], coeffs [K x (d +
        1) x nv] in local time; a fraction of 1 is the value just before the next break); None for
        arrays of other shapes (the caller's own evaluation then says what is wrong)."""
        from .._rnea_kernel import piece_peaks

        none, n = np.zeros(0), self.nv
        shapes = [np.shape(x) for x in (vlim, alim, tlim) if x is not None]
        if np.ndim(coeffs) != 3 or np.shape(coeffs)[2] != n or np.shape(breaks) != (np.shape(coeffs)[0] + 1,):
            return None
        if np.shape(coeffs)[1] < 1 or any(sh != (n,) for sh in shapes):
            return None
        return _call(
            piece_peaks,
            *self._arrays,
            *(np.ascontiguousarray(X, dtype=float) for X in (breaks, coeffs, fractions, vlim)),
            none if alim is None else np.ascontiguousarray(alim, dtype=float),
            none if tlim is None else np.ascontiguousarray(tlim, dtype=float),
        )


def _call(kernel: Any, *args: Any) -> Any:
    """``kernel(*args)``: a numba dispatcher called with the model's arrays spread (mypy reads a
    dispatcher's call as taking fixed arguments)."""
    return kernel(*args)


__all__ = ["CompiledDynamics"]
