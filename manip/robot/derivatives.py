"""Analytical derivatives of a Robot's inverse and forward dynamics, thin over Pinocchio.

The equations of motion of :mod:`.dynamics` (course notes, chapter 6, "In general, the dynamics of
a manipulator will be in the following form"), M(q) a + C(q, v) v + g(q) + tau_f(v) = tau, and
their solution for the acceleration (chapter 6, "Important Note": qdd = M^-1 (tau - ...)), are
differentiated here with Pinocchio's ``computeRNEADerivatives`` and ``computeABADerivatives``
(Carpentier and Mansard, "Analytical derivatives of rigid body dynamics algorithms", RSS 2018):

* :meth:`RobotDerivatives.inverse_dynamics_derivatives`: dtau/dq, dtau/dv and dtau/da = M(q);
* :meth:`RobotDerivatives.forward_dynamics_derivatives`: dqdd/dq, dqdd/dv and dqdd/dtau = M(q)^-1.

Both include the rotor inertia (Pinocchio's armature is part of M) and, with ``friction=True`` on
a model with motor data, the derivative of the motor friction tau_f(v) = G^2 B v + |G| Tc(sign v):
its viscous part G^2 B on the diagonal of dtau/dv, and -M^-1 diag(G^2 B) in dqdd/dv. The Coulomb
part is constant on each side of v = 0 (derivative zero there) and jumps at v = 0, where it has no
derivative: at v = 0 the derivatives returned are the viscous part's alone, as everywhere else (a
finite difference across v = 0 sees the jump instead).

Derivatives with respect to q are taken in the tangent space (nv columns: the configuration moved
as ``pin.integrate(model, q, dq)``), which is dq itself for revolute and prismatic joints.

Inputs are checked as in :mod:`.dynamics`: Pinocchio is called at once and its result tested for
finiteness, and anything Pinocchio refuses, or a non-finite test, takes the validating path (a
ShapeError naming the argument). The test, chosen per model at the first call by probing every
input entry with NaN, +inf and -inf at rest and in motion (:mod:`.sentinels`, ~1 ms): on an arm of
rotations, RNEA's is one entry of d tau/d q that every input entry reaches and where an overflow
shows (its sentinel); otherwise, and for ABA (whose accelerations flow the other way: an overflow
need not reach any one entry), it is ``vdot(d/dq, M)`` (``M^-1`` for ABA), one BLAS call that is
non-finite whenever any entry of either matrix is (0 * inf is NaN; a finite product that overflows
merely sends finite input down the validating path); and where some input entry reaches neither
matrix (a joint of a tree nothing hangs from, at rest: baxter's head), the sums of q, v and a (tau)
as well. That vdot is taken as ``x.dot(y)`` of two 1-D views of the Data's own buffers, made once
(:func:`_data_views`; 0.1x the raw call less than ``np.vdot`` of the returned matrices under load).
The results are new arrays (Pinocchio's are views of its Data, overwritten by the next call):
three ``copy()`` calls, cheaper than one buffer for the three (``np.array`` or ``np.concatenate`` of
them, then views, costs 1.3-2x more).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cached_property
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from .._util.types import ArrayLike
from ..errors import ShapeError
from . import sentinels as _sentinels
from .dynamics import FAST_PATH_ERRORS

_isfinite, _sum, _vdot, _copy = math.isfinite, sum, np.vdot, np.ndarray.copy
_ndarray, _as_array, _array = np.ndarray, _checks.as_float_array, np.array
_rnea_d, _aba_d = pin.computeRNEADerivatives, pin.computeABADerivatives
_new = tuple.__new__
_Flat = tuple[np.ndarray, np.ndarray] | None
#: The cached attributes that hold views of the Robot's Pinocchio Data (dropped by copies, __getstate__)
_DATA_BOUND = ("_rnea_fast", "_aba_fast")
_RneaFast = tuple[pin.Model, pin.Data, int | None, bool, _Flat, np.ndarray | None]
_AbaFast = tuple[pin.Model, pin.Data, bool, _Flat, np.ndarray | None]


def _data_views(call: Callable[..., tuple], model: pin.Model, data: pin.Data, states: list[list[np.ndarray]]) -> _Flat:
    """1-D views of the memory in ``data`` where ``call`` (computeRNEADerivatives, computeABADerivatives)
    leaves its d/d q and its third matrix (M, M^-1), for the whole-matrix test: ``x.dot(y)`` of them
    is a ``vdot`` of the two matrices (the same entries, paired otherwise, which the test does not
    mind) without the two views and the dispatch ``np.vdot`` costs at each call. Pinocchio returns views
    of buffers its Data allocates once; that each call returns this same memory is checked at every
    probe state, and None (``np.vdot`` of the returned matrices, at each call) is returned where not."""
    views: _Flat = None
    for inputs in states:
        dq, _, m3 = call(model, data, *inputs)
        if views is None:
            views = (dq.ravel(order="K"), m3.ravel(order="K"))
        same = (
            f.size == x.size and f.ctypes.data == x.ctypes.data and np.shares_memory(f, x)
            for f, x in zip(views, (dq, m3))
        )
        if not all(same):
            return None
    return views


class InverseDynamicsDerivatives(NamedTuple):
    """The derivatives of the joint torques tau(q, v, a) (module doc); unpacks as (dtau_dq, dtau_dv, M).

    Attributes:
        dtau_dq [nv x nv]: d tau / d q (tangent space; N m/rad, N/m).
        dtau_dv [nv x nv]: d tau / d v, the viscous friction G^2 B on its diagonal when included.
        M [nv x nv]: d tau / d a, the joint-space inertia (symmetric, rotors included).
    """

    dtau_dq: np.ndarray
    dtau_dv: np.ndarray
    M: np.ndarray


class ForwardDynamicsDerivatives(NamedTuple):
    """The derivatives of the joint accelerations qdd(q, v, tau) (module doc); unpacks as
    (dqdd_dq, dqdd_dv, Minv).

    Attributes:
        dqdd_dq [nv x nv]: d qdd / d q (tangent space).
        dqdd_dv [nv x nv]: d qdd / d v, -M^-1 diag(G^2 B) included with the friction.
        Minv [nv x nv]: d qdd / d tau = M(q)^-1 (symmetric).
    """

    dqdd_dq: np.ndarray
    dqdd_dv: np.ndarray
    Minv: np.ndarray


class RobotDerivatives:
    """The dynamics derivatives of :class:`~manip.robot.Robot` (a mixin; see the module doc)."""

    # set by Robot.__init__ (declared here for the type checker)
    _model: pin.Model
    _data: pin.Data
    _has_friction: bool
    _friction_terms: list[tuple[float, float, float]]
    _m_check: bool

    if TYPE_CHECKING:  # RobotDynamics' (the other mixin of Robot)

        def _checked(self, **arrays) -> list[np.ndarray]: ...
        def _friction_array(self, v: np.ndarray) -> np.ndarray: ...
        def _less_friction(self, tau: list, v: list) -> list: ...
        def _overflow(self, call: Callable[..., Any], what: str, **arrays: np.ndarray) -> ShapeError: ...

    def __getstate__(self) -> dict[str, Any]:
        """The Robot's attributes for copy, deepcopy and pickle, less the fast paths' tuples: their flat
        views read this Robot's own Pinocchio Data, which a copy does not share (a copy's would read
        stale memory, and a NaN would pass its whole-matrix test); a copy finds its own at its first call."""
        state = self.__dict__.copy()
        for name in _DATA_BOUND:
            state.pop(name, None)
        return state

    @cached_property
    def _viscous(self) -> np.ndarray:
        return np.array([b for b, _, _ in self._friction_terms], dtype=float).reshape(self._model.nv)

    @property
    def viscous_friction(self) -> np.ndarray:
        """The viscous friction coefficients G^2 B [nv; N m s/rad or N s/m] of the motor model (a new
        array; zeros without motor data): d tau_f / d v = diag(viscous_friction), the Coulomb part
        |G| Tc (sign v) being tau_f(v) - viscous_friction * v."""
        return self._viscous.copy()

    @cached_property
    def _probe_states(self) -> list[list[np.ndarray]]:
        """The states the fast tests are probed at (:mod:`.sentinels`): one at rest, two in motion."""
        m, nv = self._model, self._model.nv
        rng = np.random.default_rng(0)
        q = [pin.integrate(m, pin.neutral(m), rng.uniform(-1, 1, nv)) for _ in range(3)]
        rest = [q[0], np.zeros(nv), np.zeros(nv)]
        return [rest] + [[x, rng.uniform(-1, 1, nv), rng.uniform(-1, 1, nv)] for x in q[1:]]

    @cached_property
    def _rnea_fast(self) -> _RneaFast:
        """What RNEA's fast path reads, found at the first call (~1 ms) and kept in one tuple (one
        lookup per call): (model, data, the sentinel entry of d tau/d q where one stands for every
        entry of the inputs and M cannot overflow, else None: d tau/d q and M tested whole; whether
        q, v and a must be summed too, as some entry of them reaches neither; the flat views of
        Pinocchio's d tau/d q and M that the whole test reads, see :func:`_data_views`; diag(G^2 B),
        None without friction)."""
        m, d, states = self._model, self._data, self._probe_states
        k = _sentinels.sentinel(lambda q, v, a: _rnea_d(m, d, q, v, a)[0], states)
        whole = lambda q, v, a: np.array(_rnea_d(m, d, q, v, a)[0::2])  # noqa: E731
        k = k if not self._m_check else None
        inputs = k is None and not _sentinels.reaches(whole, states)
        viscous = np.diag(self._viscous) if self._has_friction else None
        return m, d, k, inputs, _data_views(_rnea_d, m, d, states), viscous

    @cached_property
    def _aba_fast(self) -> _AbaFast:
        """What ABA's fast path reads, in one tuple: (model, data, whether it must sum q, v and tau
        besides d qdd/d q and M^-1, as some entry of them reaches neither; the flat views of
        Pinocchio's d qdd/d q and M^-1 it reads; G^2 B [nv], None without friction)."""
        m, d, states = self._model, self._data, self._probe_states
        inputs = not _sentinels.reaches(lambda q, v, t: np.array(_aba_d(m, d, q, v, t)[0::2]), states)
        return m, d, inputs, _data_views(_aba_d, m, d, states), self._viscous if self._has_friction else None

    def inverse_dynamics_derivatives(
        self, q: ArrayLike, v: ArrayLike, a: ArrayLike, friction: bool = True
    ) -> InverseDynamicsDerivatives:
        """d tau / d(q, v, a) of :meth:`~manip.robot.dynamics.RobotDynamics.inverse_dynamics` (RNEA).

        Args:
            q [nq; rad or m], v [nv; rad/s or m/s], a [nv; rad/s^2 or m/s^2]: the motion.
            friction: include the motor friction's derivative (its viscous part; the module doc says
                why the Coulomb part has none, also at v = 0).

        Returns:
            :class:`InverseDynamicsDerivatives` (dtau_dq [N m/rad], dtau_dv [N m s/rad], M [kg m^2]; N/m,
            N s/m and kg on a prismatic joint's rows and columns), new [nv x nv] arrays, columns in the
            tangent space (v's coordinates).

        Example (the two-link arm: dtau/da is the mass matrix):
            >>> from manip import Robot
            >>> arm = Robot.load("planar2")
            >>> dq, dv, M = arm.inverse_dynamics_derivatives([0.3, 0.5], [0.1, -0.2], [1.0, 0.0])
            >>> bool(np.allclose(M, arm.mass_matrix([0.3, 0.5])))
            True
        """
        if type(q) is not _ndarray or type(v) is not _ndarray or type(a) is not _ndarray:  # lists: fast too
            q, v, a = map(_as_array, (q, v, a))
        try:
            # On an arm of rotations (M bounded, see mass_matrix_can_overflow): one entry of d tau/d q
            # that every input entry reaches, at rest and in motion (its sentinel, as RNEA's tau[0]: a
            # NaN or inf in q, v or a makes it non-finite, and so does an overflow, whose terms, v^2 and
            # a, all add up into the root's row). Where a joint translates, d tau/d q and M whole (one
            # vdot): a huge v overflows other entries of a prismatic arm's first; and the inputs' sums
            # where some entry of them reaches neither (module doc). A v so large that d tau/d v (linear
            # in v) overflows has overflowed d tau/d q (quadratic in v) first. Checked entry by entry and
            # on random huge inputs (tests/robot/test_dynamics_derivatives.py)
            # before the call: its first reading probes Pinocchio's data; one lookup for all it reads
            model, data, k, inputs, flat, viscous = self._rnea_fast
            dq, dv, M = _rnea_d(model, data, q, v, a)
            if k is not None:
                s = dq.item(k)  # every entry of q, v and a reaches it, at rest and in motion
            else:  # non-finite if any entry of d tau/d q or M is (module doc)
                # flat views of the data's own d tau/d q and M: one ndarray.dot, no view or dispatch per call
                s = flat[0].dot(flat[1]) if flat is not None else _vdot(dq, M.T)
                if inputs:
                    s += _sum(q.tolist()) + _sum(v.tolist()) + _sum(a.tolist())  # type: ignore[union-attr]
            if _isfinite(s) and q.ndim + v.ndim + a.ndim == 3:  # type: ignore[union-attr]
                return _new(  # a NamedTuple built as a tuple: its generated __new__ costs 0.7 us more
                    InverseDynamicsDerivatives,
                    (_copy(dq), dv + viscous if friction and viscous is not None else _copy(dv), _copy(M)),
                )
        except FAST_PATH_ERRORS:  # re-validated below, with an error naming the argument
            pass
        q, v, a = self._checked(q=q, v=v, a=a)
        fric = friction and self._has_friction

        def call(q, v, a):
            dq, dv, M = _rnea_d(self._model, self._data, q, v, a)
            return np.array((dq, dv + np.diag(self._viscous) if fric else dv, M))

        out = self._all_finite(call, "the torques' derivatives", q=q, v=v, a=a)
        return InverseDynamicsDerivatives(out[0], out[1], out[2])

    def forward_dynamics_derivatives(
        self, q: ArrayLike, v: ArrayLike, tau: ArrayLike, friction: bool = True
    ) -> ForwardDynamicsDerivatives:
        """d qdd / d(q, v, tau) of :meth:`~manip.robot.dynamics.RobotDynamics.forward_dynamics` (ABA).

        With friction, qdd = ABA(q, v, tau - tau_f(v)): dqdd/dq is ABA's at the torque tau - tau_f(v),
        dqdd/dv is ABA's minus M^-1 diag(G^2 B) (the viscous part; module doc for v = 0).

        Args:
            q [nq; rad or m], v [nv; rad/s or m/s], tau [nv; N m or N]: the state and the applied torques.
            friction: include the motor friction (as forward_dynamics does).

        Returns:
            :class:`ForwardDynamicsDerivatives` (dqdd_dq [1/s^2], dqdd_dv [1/s], Minv [1/(kg m^2)] on
            revolute joints), new [nv x nv] arrays, columns in the tangent space (v's coordinates).

        Example (dqdd/dtau is the inverse of the mass matrix):
            >>> from manip import Robot
            >>> arm = Robot.load("planar2")
            >>> dq, dv, Minv = arm.forward_dynamics_derivatives([0.3, 0.5], [0.1, -0.2], [1.0, 0.0])
            >>> bool(np.allclose(Minv @ arm.mass_matrix([0.3, 0.5]), np.eye(2)))
            True
        """
        if type(q) is not _ndarray or type(v) is not _ndarray or type(tau) is not _ndarray:  # lists: fast too
            q, v, tau = map(_as_array, (q, v, tau))
        try:
            # d qdd/d q and M^-1 whole, in one vdot (ABA's accelerations flow the other way from RNEA's
            # forces: an overflow need not reach any one entry), and the inputs' sums where some entry
            # of them reaches neither (module doc)
            model, data, inputs, flat, motor = self._aba_fast  # before the call: it probes the data
            # with friction, tau - tau_f(v) on floats in one array (no numpy subtraction, see _less_friction)
            t = _array(self._less_friction(tau.tolist(), v.tolist())) if friction and motor is not None else tau  # type: ignore[union-attr]
            dq, dv, Mi = _aba_d(model, data, q, v, t)
            # non-finite if any entry of d qdd/d q or M^-1 is (module doc), read through flat views of the data
            s = flat[0].dot(flat[1]) if flat is not None else _vdot(dq, Mi)
            if inputs:
                s += _sum(q.tolist()) + _sum(v.tolist()) + _sum(tau.tolist())  # type: ignore[union-attr]
            if _isfinite(s) and q.ndim + v.ndim + tau.ndim == 3:  # type: ignore[union-attr]
                return _new(
                    ForwardDynamicsDerivatives,
                    (_copy(dq), dv - Mi * motor if t is not tau else _copy(dv), _copy(Mi)),
                )
        except FAST_PATH_ERRORS:
            pass
        q, v, tau = self._checked(q=q, v=v, tau=tau)
        fric = friction and self._has_friction

        def call(q, v, tau):
            dq, dv, Mi = _aba_d(self._model, self._data, q, v, tau - self._friction_array(v) if fric else tau)
            return np.array((dq, dv - Mi * self._viscous if fric else dv, Mi))

        out = self._all_finite(call, "the accelerations' derivatives", q=q, v=v, tau=tau)
        return ForwardDynamicsDerivatives(out[0], out[1], out[2])

    def _all_finite(self, call: Callable[..., np.ndarray], what: str, **arrays: np.ndarray) -> np.ndarray:
        """``call(*arrays)`` (validated inputs) when it is finite, else the overflow's ShapeError."""
        with np.errstate(all="ignore"):
            out = call(*arrays.values())
        if np.isfinite(out).all():
            return out
        raise self._overflow(call, what, **arrays)


__all__ = ["ForwardDynamicsDerivatives", "InverseDynamicsDerivatives", "RobotDerivatives"]
