"""Rigid-body dynamics of a Robot, thin over Pinocchio (course notes, chapter 6).

The equations of motion are M(q) a + C(q, v) v + g(q) + tau_f(v) = tau (+ J^T F for a wrench F the
end effector exerts), with

* M the joint-space inertia (CRBA), including the reflected rotor inertia G^2 Jm of the motors
  (Pinocchio's ``armature``) when the DH table has motor data;
* C the Coriolis/centrifugal matrix (C v the velocity terms; dM/dt - 2C is skew-symmetric) and g
  the gravity torques (g = dP/dq);
* tau_f the joint friction from the motor data, reflected through the gear: viscous G^2 B v and
  Coulomb |G| Tc+ (v > 0) or |G| Tc- (v < 0), zero at v = 0 (as in Corke's toolbox).

Each method's docstring says which of these terms it includes. Inputs are checked with one shape
test (Pinocchio's own, turned into a ShapeError) and one finiteness test; results are new arrays.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .._util import checks as _checks
from .._util.types import ArrayLike

if TYPE_CHECKING:
    from .robot import Robot

_isfinite, _fsum, _ndarray, _as_array, _array = math.isfinite, math.fsum, np.ndarray, _checks.as_float_array, np.array
_crba, _rnea, _aba = pin.crba, pin.rnea, pin.aba
_gravity, _nle, _coriolis = pin.computeGeneralizedGravity, pin.nonLinearEffects, pin.computeCoriolisMatrix
_ZEROS = itertools.repeat(0.0)  # an endless 0.0, 0.0, ... (zip stops at the shorter list)
# The finiteness test of the fast paths. Where one entry of the result is non-finite whenever any
# input entry is (its "sentinel", found per model by _sentinels.find when the Robot is built: tau[0]
# for a serial arm), the test reads that entry alone: isfinite(x.item(k)), 0.05 us. Otherwise it is
# isfinite(fsum(x.tolist())) over the result or over the inputs, 0.15-0.2 us for 6-9 numbers. Finite
# but huge input (a = 1e308) that overflows is caught the same way: RNEA's (and NLE's) link forces all
# add up into the root joint's, so an overflow anywhere reaches tau[0] (60,000 random huge inputs on
# 4 arms: none missed); ABA's accelerations flow the other way, so ABA sums its whole result, and
# Coriolis, linear in v, bounds v.v (see coriolis). A sum that overflows merely sends finite input
# down the slow path, which tests exactly and names the argument whose values overflow the result.
# test_every_non_finite_input_is_named checks both tests entry by entry on revolute, prismatic,
# continuous, free-flyer and tree models; q.ndim keeps rejecting a q that is not 1-D (Pinocchio
# takes a column), as the slow path does.

#: What a fast path raises on input the validating path must see (found by trying every call on
#: scalars, lists, tuples, strings, None, dicts, complex, object, 0-d and 2-D arrays, wrong sizes and
#: non-finite values): Pinocchio's bindings raise a TypeError (Boost.Python.ArgumentError) for what
#: is not a real numpy array of one or two dimensions and a ValueError for a wrong size; ``fsum``
#: raises a ValueError for inf - inf and an OverflowError for finite values whose sum overflows; a
#: column's ``tolist()`` makes nested lists, which ``fsum`` and the friction's arithmetic refuse with
#: a TypeError; an input that reached Pinocchio only through arithmetic (a list or scalar ``tau``
#: minus the friction torques) has no ``ndim``: AttributeError; and the finiteness tests raise
#: ValueError. Anything else is a bug and propagates.
FAST_PATH_ERRORS = (TypeError, ValueError, OverflowError, AttributeError)


class RobotDynamics:
    """The dynamics queries of :class:`~manip.robot.Robot` (a mixin; see the module doc).

    Each call first tries Pinocchio directly with one finiteness test; when that raises one of
    :data:`FAST_PATH_ERRORS` or the test fails, the inputs are validated (a ShapeError names the
    argument) and the call is made again. (Inputs are ArrayLike;
    the fast paths read array attributes only after Pinocchio accepted them as arrays, hence their
    ``type: ignore[union-attr]``: a list raises there and takes the validating path.)
    """

    # set by Robot.__init__ (declared here for the type checker)
    _model: pin.Model
    _data: pin.Data
    _has_friction: bool
    _friction_terms: list[tuple[float, float, float]]
    _k_rnea: int | None
    _k_nle: int | None
    _k_gravity: int | None
    _k_coriolis: int | None
    _m_check: bool  # mass_matrix_can_overflow(model)

    if TYPE_CHECKING:  # Robot's, used by inverse_dynamics' wrench term

        def jacobian(self, q, frame: str | None = None, reference: str = "world") -> np.ndarray: ...

    def _checked(self, **arrays) -> list[np.ndarray]:
        """The named arrays (q: nq entries, any other name: nv) as finite float arrays; ShapeError naming one."""
        out = []
        for name, x in arrays.items():
            n = self._model.nq if name == "q" else self._model.nv
            out.append(_checks.array(x, (n,), name))
        return out

    def friction(self, v: ArrayLike) -> np.ndarray:
        """Joint friction torques tau_f(v) [nv, N m or N] of the motor model (a DH table's ``motor``
        data): G^2 B v + |G| Tc(sign v), zero where v = 0 (notes, chapter 5); zeros without motor data."""
        (v,) = self._checked(v=v)
        return self._finite(self._friction_array(v), self._friction_array, "the friction torques", v=v)

    def _friction_array(self, v: np.ndarray) -> np.ndarray:
        return np.array(self._friction_list(v.tolist()))

    def _friction_list(self, v: list, plus=_ZEROS) -> list:
        """``plus + tau_f(v)`` on Python floats (lists): 6 joints cost about 1 us, half of what the
        same in numpy calls costs (this runs in every inverse and forward dynamics call with friction,
        and at every simulation step)."""
        return [
            t + b * x + (p if x > 0.0 else (n if x < 0.0 else 0.0))
            for t, x, (b, p, n) in zip(plus, v, self._friction_terms)
        ]

    def _less_friction(self, tau: list, v: list) -> list:
        """``tau - tau_f(v)`` on Python floats (lists), for ABA: one list and one array where the
        numpy subtraction of :meth:`_friction_array` costs a ufunc call more; zip's ``strict`` makes a
        tau or v of another length raise (ValueError), as numpy's subtraction did."""
        return [
            t - (b * x + (p if x > 0.0 else (n if x < 0.0 else 0.0)))
            for t, x, (b, p, n) in zip(tau, v, self._friction_terms, strict=True)
        ]

    @property
    def has_friction(self) -> bool:
        """True when the model has motor friction (from a DH table's motor data)."""
        return self._has_friction

    def mass_matrix(self, q: ArrayLike) -> np.ndarray:
        """Joint-space inertia M(q) [nv x nv], full and symmetric (CRBA), including rotor inertia."""
        if type(q) is not _ndarray:  # a list or tuple of reals takes the fast path too
            q = _as_array(q)
        try:
            # q is summed, as M does not depend on q[0]. Where a joint translates (a huge prismatic q
            # overflows M), the translations' coordinates are bounded too (|q_i| < 1e100: M cannot
            # overflow then, see mass_matrix_q_limit; a comparison each), or where no such bound holds M's
            # diagonal is summed: it is finite only if every entry is (M is positive definite,
            # |M_ij| <= sqrt(M_ii M_jj)). Without one, M is bounded whatever q is (mass_matrix_can_overflow)
            M = _crba(self._model, self._data, q)
            qs = q.tolist()  # type: ignore[union-attr]
            if not self._m_check:
                ok = _isfinite(_fsum(qs))
            elif (bounded := self._q_limit) is not None:  # the translations' |q_i| below 1e100
                ok, (lim, idx) = _isfinite(_fsum(qs)), bounded
                for i in idx:
                    ok = ok and -lim < qs[i] < lim
            else:
                ok = _isfinite(_fsum(qs + M.diagonal().tolist()))
            if ok:
                return M
        except FAST_PATH_ERRORS:  # re-validated below, with an error naming the argument
            pass
        (q,) = self._checked(q=q)
        return self._finite(self._crba(q), self._crba, "the mass matrix", q=q)

    @cached_property
    def _q_limit(self) -> tuple[float, tuple[int, ...]] | None:
        """mass_matrix_q_limit of the model (where ``_m_check``): the translations' |q_i| below which
        M cannot overflow, and their indices."""
        return mass_matrix_q_limit(self._model)

    def _crba(self, q: np.ndarray) -> np.ndarray:
        return _crba(self._model, self._data, q)

    def coriolis(self, q: ArrayLike, v: ArrayLike) -> np.ndarray:
        """Coriolis/centrifugal matrix C(q, v) [nv x nv] (Pinocchio's): C v are the velocity terms."""
        if type(q) is not _ndarray or type(v) is not _ndarray:  # lists, tuples: the fast path too
            q, v = map(_as_array, (q, v))
        try:
            # C is linear in v with the model's bounded coefficients: v.v < 1e200 rules out an overflow
            # (and a NaN or inf in v); the sentinel entry catches one in q
            C, k = _coriolis(self._model, self._data, q, v), self._k_coriolis
            if (
                _isfinite(C.item(k) if k is not None else _fsum(q.tolist()))  # type: ignore[union-attr]
                and v.dot(v) < 1e200  # type: ignore[union-attr]
                and q.ndim + v.ndim == 2  # type: ignore[union-attr]
            ):
                return C
        except FAST_PATH_ERRORS:
            pass
        q, v = self._checked(q=q, v=v)
        C = _coriolis(self._model, self._data, q, v)
        return self._finite(C, lambda q, v: _coriolis(self._model, self._data, q, v), "the Coriolis terms", q=q, v=v)

    def gravity(self, q: ArrayLike) -> np.ndarray:
        """Gravity torques g(q) [nv; N m or N] (= rnea(q, 0, 0))."""
        if type(q) is not _ndarray:  # a list or tuple of reals takes the fast path too
            q = _as_array(q)
        try:
            g, k = _gravity(self._model, self._data, q), self._k_gravity
            if _isfinite(g.item(k) if k is not None else _fsum(q.tolist())) and q.ndim == 1:  # type: ignore[union-attr]
                return g
        except FAST_PATH_ERRORS:
            pass
        (q,) = self._checked(q=q)
        return self._finite(
            _gravity(self._model, self._data, q), lambda q: _gravity(self._model, self._data, q), "the torques", q=q
        )

    def nonlinear_effects(self, q: ArrayLike, v: ArrayLike) -> np.ndarray:
        """C(q, v) v + g(q) [nv] (no friction)."""
        if type(q) is not _ndarray or type(v) is not _ndarray:  # lists, tuples: the fast path too
            q, v = map(_as_array, (q, v))
        try:
            h, k = _nle(self._model, self._data, q, v), self._k_nle
            if _isfinite(h.item(k) if k is not None else _fsum(h.tolist())) and q.ndim + v.ndim == 2:  # type: ignore[union-attr]
                return h
        except FAST_PATH_ERRORS:
            pass
        q, v = self._checked(q=q, v=v)
        h = _nle(self._model, self._data, q, v)
        return self._finite(h, lambda q, v: _nle(self._model, self._data, q, v), "the torques", q=q, v=v)

    def inverse_dynamics(
        self,
        q: ArrayLike,
        v: ArrayLike,
        a: ArrayLike,
        wrench: ArrayLike | None = None,
        friction: bool = True,
        frame: str | None = None,
    ) -> np.ndarray:
        """Joint torques [nv] for the motion (q, v, a) (RNEA): M a + C v + g (+ tau_f(v) + J^T F).

        Args:
            wrench: [fx fy fz mx my mz] [N, N m] that ``frame`` (default: the end effector) exerts on
                its environment, at its origin in world axes (as in
                :func:`~manip.kinematics.static_torques`); None for free motion.
            friction: add the motor friction tau_f(v) (when the model has it).
        """
        if (
            type(q) is not _ndarray or type(v) is not _ndarray or type(a) is not _ndarray
        ):  # lists, tuples: the fast path too
            q, v, a = map(_as_array, (q, v, a))
        try:
            tau, k = _rnea(self._model, self._data, q, v, a), self._k_rnea
            if friction and self._has_friction:  # the friction joins the result, summed whole (per joint)
                total = self._friction_list(v.tolist(), tau.tolist())  # type: ignore[union-attr]
                if not _isfinite(_fsum(total)) or q.ndim + v.ndim + a.ndim != 3:  # type: ignore[union-attr]
                    raise ValueError
                tau = np.array(total)
            elif not _isfinite(tau.item(k) if k is not None else _fsum(tau.tolist())) or q.ndim + v.ndim + a.ndim != 3:  # type: ignore[union-attr]
                raise ValueError
        except FAST_PATH_ERRORS:
            q, v, a = self._checked(q=q, v=v, a=a)
            fric = friction and self._has_friction

            def call(q, v, a):
                tau = _rnea(self._model, self._data, q, v, a)
                return np.array(self._friction_list(v.tolist(), tau.tolist())) if fric else tau

            tau = self._finite(call(q, v, a), call, "the torques", q=q, v=v, a=a)
        if wrench is not None:
            F = _checks.array(wrench, (6,), "wrench")
            with np.errstate(over="ignore", invalid="ignore"):
                tau = tau + self.jacobian(q, frame).T @ F
            if not np.isfinite(tau).all():
                raise _checks.overflow("wrench", F, "the torques")
        return tau

    def forward_dynamics(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike, friction: bool = True) -> np.ndarray:
        """Joint accelerations [nv] under torques ``tau`` (ABA): M^-1 (tau - C v - g - tau_f(v))."""
        fric = friction and self._has_friction
        if (
            type(q) is not _ndarray or type(v) is not _ndarray or type(tau) is not _ndarray
        ):  # lists, tuples: the fast path too
            q, v, tau = map(_as_array, (q, v, tau))
        try:
            t = _array(self._less_friction(tau.tolist(), v.tolist())) if fric else tau  # type: ignore[union-attr]
            a = _aba(self._model, self._data, q, v, t)
            if _isfinite(_fsum(a.tolist())) and q.ndim + v.ndim + tau.ndim == 3:  # type: ignore[union-attr]  # summed whole, as in RNEA
                return a
        except FAST_PATH_ERRORS:
            pass
        q, v, tau = self._checked(q=q, v=v, tau=tau)

        def call(q, v, tau):
            return _aba(self._model, self._data, q, v, tau - self._friction_array(v) if fric else tau)

        return self._finite(call(q, v, tau), call, "the accelerations", q=q, v=v, tau=tau)

    def kinetic_energy(self, q: ArrayLike, v: ArrayLike) -> float:
        """Kinetic energy [J] = v^T M v / 2, rotors included (Pinocchio adds armature v^2 / 2)."""
        q, v = self._checked(q=q, v=v)
        e = pin.computeKineticEnergy(self._model, self._data, q, v)
        if _isfinite(e):
            return float(e)
        energy = pin.computeKineticEnergy
        raise self._overflow(lambda q, v: energy(self._model, self._data, q, v), "the kinetic energy", q=q, v=v)

    def potential_energy(self, q: ArrayLike) -> float:
        """Gravitational potential energy [J] (zero at the world origin's height)."""
        (q,) = self._checked(q=q)
        e = pin.computePotentialEnergy(self._model, self._data, q)
        if _isfinite(e):
            return float(e)
        raise self._overflow(
            lambda q: pin.computePotentialEnergy(self._model, self._data, q), "the potential energy", q=q
        )

    def _finite(self, x: np.ndarray, call: Callable[..., Any], what: str, **arrays: np.ndarray) -> np.ndarray:
        """x when it is finite, else the ShapeError of :meth:`_overflow` (``x = call(*arrays)``)."""
        if np.isfinite(x).all():
            return x
        raise self._overflow(call, what, **arrays)

    def _overflow(self, call: Callable[..., Any], what: str, **arrays: np.ndarray) -> _checks.ShapeError:
        """The ShapeError for finite inputs whose result ``call(*arrays)`` overflows (tau = 1e308, v =
        1e160 in the kinetic energy, a prismatic q = 1e200 in M): it names the first argument that,
        made moderate (q: the neutral configuration; v, a, tau: clipped to [-1, 1]), makes the
        result finite, or all of them (comma-separated) when none alone does."""
        for name, x in arrays.items():
            trial = dict(arrays, **{name: pin.neutral(self._model) if name == "q" else np.clip(x, -1.0, 1.0)})
            with np.errstate(all="ignore"):
                if np.isfinite(call(*trial.values())).all():
                    return _checks.overflow(name, x, what)
        names = ", ".join(arrays)
        return _checks.overflow(names, tuple(arrays.values()), what)


def _inertia_bound(model: pin.Model, reach: float) -> float:
    """A bound on |M_ij| at every configuration whose joint origins lie within ``reach`` of the base
    (a sum over the bodies of inertia + mass (1 + reach + lever)^2, rotors added), times nv^2."""
    bound = 0.0
    for Y in model.inertias:
        arm = 1.0 + reach + float(np.linalg.norm(Y.lever))
        bound += float(np.abs(Y.inertia).sum()) + Y.mass * arm * arm
    bound += float(np.abs(model.armature).sum())
    return bound * max(model.nv, 1) ** 2


def mass_matrix_can_overflow(model: pin.Model) -> bool:
    """Whether M(q) may overflow at some finite q: where a joint is not a rotation (a prismatic, planar
    or free-flyer joint carries the bodies after it arbitrarily far), or where the bound of M's entries
    over all configurations, sum of (inertia + mass (reach + lever)^2), is not far below the float range."""
    turning = ("JointModelR", "JointModelSpherical")  # RX..RZ, RevoluteUnaligned, RUBX..; Spherical(ZYX)
    if not all(j.shortname().startswith(turning) for j in model.joints[1:]):
        return True
    reach = sum(float(np.linalg.norm(p.translation)) for p in model.jointPlacements)
    return not _inertia_bound(model, reach) < 1e300


#: The bound on |q_i| of :func:`mass_matrix_q_limit`: a prismatic joint moved 1e100 m carries a body
#: of mass m to m 1e200 in M, far below the float range for any mass a model file is allowed.
Q_LIMIT = 1e100


def mass_matrix_q_limit(model: pin.Model, limit: float = Q_LIMIT) -> tuple[float, tuple[int, ...]] | None:
    """A bound on the translations' coordinates within which M(q) cannot overflow, for mass_matrix's
    fast test (a comparison per translation instead of a sum over M's diagonal): (``limit``, the
    indices in q of the prismatic joints) where every joint is a 1-DoF rotation or translation (a
    prismatic joint moves the bodies after it by |q_i| |axis|, a rotation by nothing whatever its
    angle) and the bound of M's entries with the bodies moved that far is far below the float
    range; None otherwise (other joints: M's diagonal is tested)."""
    travel, idx = 0.0, []
    for j in model.joints[1:]:
        name = j.shortname()
        if name in ("JointModelRX", "JointModelRY", "JointModelRZ"):
            continue
        if name in ("JointModelPX", "JointModelPY", "JointModelPZ"):
            travel += 1.0
        elif name == "JointModelPrismaticUnaligned":
            travel += float(np.linalg.norm(j.extract().axis))
        else:
            return None
        idx.append(j.idx_q)
    reach = sum(float(np.linalg.norm(p.translation)) for p in model.jointPlacements)
    return (limit, tuple(idx)) if _inertia_bound(model, reach + travel * limit) < 1e300 else None


def motor_terms(table: Any, nv: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(armature G^2 Jm, viscous G^2 B, Coulomb |G| Tc+, Coulomb |G| Tc-) [nv each] of a DH table."""
    arm, vis, cp, cn = (np.zeros(nv) for _ in range(4))
    for i, j in enumerate(table.joints):
        m = j.motor
        if m is not None:
            G = m.gear
            arm[i], vis[i] = G * G * m.inertia, G * G * m.viscous
            cp[i], cn[i] = abs(G) * m.coulomb[0], abs(G) * m.coulomb[1]
    return arm, vis, cp, cn


def max_inertia(robot: Robot, samples: int = 2000, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The largest diagonal inertia m_ii of M(q) over configurations within the limits, per joint.

    m_ii is the effective moment of inertia seen at joint i (its motor); it depends on the joints
    after i (course notes, chapter 6, "effective moment of inertia seen at each joint"). Its largest
    value is what independent-joint PD design sizes joint i's gains for (the notes' m11max, chapter 8).
    Found by a random search over ``samples`` configurations, then refined by coordinate ascent (3
    sweeps of a 61-point grid over every 1-DoF joint's range): samples + 3 * 61 * nv * (1-DoF joints)
    mass matrices (6,788 for the PUMA 560 with 200 samples).

    Args:
        robot: the Robot (its mass matrix includes the rotor inertia, see the module doc).
        samples: random configurations within the limits.  seed: their random generator's seed.

    Returns:
        (m [nv; kg m^2 or kg], where [nv x nq]: row i the configuration at which m_ii was found).
    """
    Q = robot.random_q(_checks.rng(seed), samples)
    D = np.array([np.diag(robot.mass_matrix(q)) for q in Q])
    best_q = Q[D.argmax(axis=0)].copy()
    best = D.max(axis=0)
    lo, hi = robot.lower, robot.upper
    # the coordinates of 1-DoF joints: a continuous joint's (cos, sin) or a quaternion is not moved
    # one coordinate at a time (that would leave the configuration space)
    single = [j.idx_q for j in robot.model.joints[1:] if j.nq == 1]
    for i in range(robot.nv):  # refine joint i's maximiser one coordinate at a time
        q = best_q[i]
        for _ in range(3):
            for j in single:
                grid = np.linspace(lo[j], hi[j], 61)
                vals = []
                for g in grid:
                    q2 = q.copy()
                    q2[j] = g
                    vals.append(robot.mass_matrix(q2)[i, i])
                k = int(np.argmax(vals))
                if vals[k] > best[i]:
                    best[i], q[j] = vals[k], grid[k]
        best_q[i] = q
    return best, best_q


__all__ = [
    "FAST_PATH_ERRORS",
    "Q_LIMIT",
    "RobotDynamics",
    "mass_matrix_can_overflow",
    "mass_matrix_q_limit",
    "max_inertia",
    "motor_terms",
]
