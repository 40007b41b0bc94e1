"""The certificate that a timed trajectory is collision-free between its samples (course notes,
chapter 7): :func:`certify` and :func:`certify_path` (:mod:`.core`, whose module doc states the
bound (1) and how it is used), the bound itself (:mod:`.bounds`: lever arms, speed bounds, motion
rates), coal's conservative advancement and the :class:`Certificate` (:mod:`.advance`), the samples
of a sphere checker (:mod:`.cover`), and the certificate of one short straight motion pair by pair
(:mod:`.segment`: the planner's escapes from a start or goal the spheres refuse)."""

from .advance import CLEARANCES, MAX_CERTIFY_CHECKS, Certificate
from .advance import LOOKAHEAD as LOOKAHEAD
from .bounds import lever_arms, motion_rates, speed_bounds
from .core import certify, certify_path, sphere_bounds
from .cover import MAX_PAIR_SAMPLES as MAX_PAIR_SAMPLES
from .cover import MAX_SPHERE_SAMPLES as MAX_SPHERE_SAMPLES
from .cover import PAIR_SPACING as PAIR_SPACING
from .cover import SPHERE_SPACING as SPHERE_SPACING
from .cover import sphere_cover

__all__ = [
    "Certificate",
    "certify",
    "certify_path",
    "sphere_bounds",
    "speed_bounds",
    "lever_arms",
    "motion_rates",
    "sphere_cover",
    "CLEARANCES",
    "MAX_CERTIFY_CHECKS",
]
