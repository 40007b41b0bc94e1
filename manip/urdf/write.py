"""DH table -> URDF, built through yourdfpy's objects (course notes, chapter 3).

Layout of the generated robot (``n`` joints):

* ``base`` (the URDF root, the world) --fixed, the table's base transform--> ``link0`` (DH frame 0).
* ``standard`` convention, for i = 1..n: ``link{i-1}`` --joint i, origin Rz(theta_i) Tz(d_i) (the
  row's offsets), axis z--> ``link{i}_root`` --fixed, Tx(a_i) Rx(alpha_i)--> ``link{i}`` (DH frame i).
  The moving frame sits on joint i's axis z_{i-1}; DH frame i is at the far end of link i, so a
  second (fixed) URDF joint is needed wherever a_i != 0.
* ``modified`` convention, for i = 1..n: ``link{i-1}`` --joint i, origin Rx(alpha_{i-1})
  Tx(a_{i-1}) Rz(theta_i) Tz(d_i), axis z--> ``link{i}`` (DH frame i, on joint i's axis).
* ``link{n}`` --fixed, the table's tool transform--> ``tool``.

So Pinocchio's FK of ``link{i}`` equals ``table.frames(q)[i]`` and that of ``tool`` equals
``table.fk(q)``. Link i's inertial (mass, com, inertia about the com, frame i) sits on ``link{i}``;
a link without mass gets :data:`DEFAULT_MASS` and :data:`DEFAULT_INERTIA` so that dynamics stays
well-posed, and a note in the file says so. Limits are always written (Pinocchio rejects a movable
joint without them): a joint without limits gets +-pi rad or +-1 m, velocity and effort limits
default to :data:`DEFAULT_VELOCITY` / :data:`DEFAULT_EFFORT`; each default is noted in the file.
Visuals: a cylinder along each joint axis and one between consecutive frame origins, of the table's
``radius`` (default :func:`link_radius`). Each visual is also written as a ``<collision>`` element of
the same shape and pose, so that :class:`manip.collision.Scene` checks what the viewer shows, except
a prismatic joint's stroke rod: it slides through the previous link's housing by design (the
Stanford arm's boom through its shoulder), so it would collide with it in most configurations; and
except where joints meet at one point (the Puma's shoulder and wrist): there the housings are one
ball and the other links keep clear of it (:mod:`manip.urdf.clearance`), so that no two links that
are not neighbours touch in every configuration. Each such point is noted in the file.

:func:`check_model` compares a model built from the table with the table's DH product;
:meth:`manip.Robot.from_dh` calls it on every build.
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
import pinocchio as pin
from lxml import etree

from .._util import checks as _checks
from .._util.version import __version__
from ..dh.table import DHTable, dh_matrix
from ..dh.validate import DEFAULT_LIMITS  # a row without limits: +-pi rad, +-1 m (its poses are checked on them)
from ..errors import ArgumentTypeError, DHTableError
from ..limits import MAX_SAMPLES
from ..spatial import transform
from . import clearance
from .read import load

DEFAULT_VELOCITY = {"revolute": 3.0, "prismatic": 1.0}  # rad/s, m/s
DEFAULT_EFFORT = {"revolute": 100.0, "prismatic": 1000.0}  # N m, N
DEFAULT_MASS = 1e-3  # kg
DEFAULT_INERTIA = 1e-6  # kg m^2, on each principal axis (a 1 g, 5 cm ball)

_COLORS = {
    "manip_link": (0.62, 0.66, 0.72, 1.0),
    "manip_joint": (0.96, 0.56, 0.12, 1.0),
    "manip_tool": (0.85, 0.15, 0.15, 1.0),
}


def link_names(table: DHTable) -> list[str]:
    """Names of the URDF links of the DH frames 0..n (``link0`` .. ``link{n}``)."""
    return [f"link{i}" for i in range(table.n + 1)]


def from_dh(table: DHTable) -> str:
    """URDF XML text of a DH table (see the module doc for the layout and the defaults).

    Example:
        >>> from manip.dh import DHJoint, DHTable
        >>> xml = from_dh(DHTable([DHJoint("revolute", a=1.0), DHJoint("revolute", a=1.0)], name="rr"))
        >>> xml.count("<joint "), 'name="link2"' in xml
        (6, True)
    """
    import yourdfpy as yd

    # One function of 60-odd lines on purpose: a single pass down the table writes, per joint, its
    # URDF joint, the fixed joint after it, the links' visuals and inertials and the notes on defaults,
    # in URDF order; each step reads the previous link's name and fills the same four collections.
    if not isinstance(table, DHTable):
        raise ArgumentTypeError("from_dh: table", "a DHTable", type(table).__name__)
    notes: list[str] = []
    if table.inertia_check != "physical":  # read back by manip.urdf.load, so that the URDF loads as the table did
        notes.append(f"inertia_check={table.inertia_check} (the table's: its inertias are a published model's)")
    r = _radius(table)
    notes += clearance.notes(table, r)
    visuals: dict[str, list] = defaultdict(list)
    inertials: dict[str, object] = {}
    order = ["base", "link0"]  # link names, parents first
    visuals["base"] += _segment(table.base[:3, 3], r, "manip_link")
    joints = [_fixed("base_to_link0", "base", "link0", table.base)]
    prev = "link0"
    for i, j in enumerate(table.joints, start=1):
        lo, hi = j.limits if j.limits is not None else DEFAULT_LIMITS[j.type]
        if j.limits is None:
            notes.append(f"joint {j.name}: no limits in the table; [{lo:.6g}, {hi:.6g}] written")
        vel = j.velocity if j.velocity is not None else DEFAULT_VELOCITY[j.type]
        eff = j.effort if j.effort is not None else DEFAULT_EFFORT[j.type]
        if j.velocity is None or j.effort is None:
            notes.append(f"joint {j.name}: default velocity {vel:g} / effort {eff:g} limits written")
        if table.convention == "standard":
            origin, moving = dh_matrix(0.0, 0.0, j.d, j.theta), f"link{i}_root"  # Rz(theta) Tz(d)
        else:
            origin, moving = dh_matrix(j.a, j.alpha, j.d, j.theta, "modified"), f"link{i}"
        joints.append(
            yd.Joint(
                j.name,
                type=j.type,
                parent=prev,
                child=moving,
                origin=origin,
                axis=np.array([0.0, 0.0, 1.0]),
                dynamics=_dynamics(j),
                limit=yd.Limit(effort=eff, velocity=vel, lower=lo, upper=hi),
            )
        )
        visuals[prev] += _segment(origin[:3, 3], r, "manip_link")
        visuals[moving] += _joint_visual(j.type, r, lo, hi)
        if table.convention == "standard":
            fixed = dh_matrix(j.a, j.alpha, 0.0, 0.0)  # Tx(a) Rx(alpha)
            visuals[moving] += _segment(fixed[:3, 3], r, "manip_link")
            joints.append(_fixed(f"{moving}_to_link{i}", moving, f"link{i}", fixed))
            order.append(moving)
        order.append(f"link{i}")
        inertials[f"link{i}"], defaulted = _inertial(j)
        if defaulted:
            notes.append(f"link{i}: no mass in the table; {DEFAULT_MASS:g} kg, {DEFAULT_INERTIA:g} kg m^2 written")
        prev = f"link{i}"
    visuals[prev] += _segment(table.tool[:3, 3], r, "manip_link")
    visuals[prev].append(_visual(transform(p=table.tool[:3, 3]), yd.Sphere(1.3 * r), "manip_tool"))
    joints.append(_fixed(f"link{table.n}_to_tool", prev, "tool", table.tool))
    order.append("tool")
    zoned = clearance.link_zones(table, r)
    links = [
        yd.Link(
            name,
            inertial=inertials.get(name),
            visuals=visuals[name],
            collisions=_collisions(name, clearance.shapes(visuals[name], zoned.get(name, []), r)),
        )
        for name in order
    ]

    name = table.name or "dh_robot"
    robot = yd.Robot(name=name, links=links, joints=joints)
    root = yd.URDF(robot=robot, build_scene_graph=False, load_meshes=False).write_xml().getroot()
    header = (
        f" Generated by manip {__version__} from the DH table {name!r} ({table.convention} convention). "
        "Do not edit: edit the table and regenerate it (manip dh2urdf). "
    )
    root.insert(0, etree.Comment(header))
    for k, note in enumerate(notes, start=1):
        root.insert(k, etree.Comment(f" manip: {note} "))
    return etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="utf-8").decode()


# ---------------------------------------------------------------------------- pieces


def _fixed(name, parent, child, origin):
    import yourdfpy as yd

    return yd.Joint(name, type="fixed", parent=parent, child=child, origin=np.array(origin, dtype=float))


def _collisions(link: str, shapes: list) -> list:
    """The link's collision elements [(origin, geometry)], named ``{link}_{k}``."""
    import yourdfpy as yd

    return [yd.Collision(name=f"{link}_{k}", origin=T, geometry=g) for k, (T, g) in enumerate(shapes)]


def _radius(table: DHTable) -> float:
    """The table's ``radius``, or :func:`link_radius`."""
    return table.radius if table.radius is not None else link_radius(table)


def link_radius(table: DHTable) -> float:
    """Default radius [m] of the generated links: 2.5% of the reach (sum of |a| + |d| and the tool
    offset), within [8, 50] mm."""
    reach = sum(abs(j.a) + abs(j.d) for j in table.joints) + float(np.linalg.norm(table.tool[:3, 3]))
    return float(np.clip(0.025 * max(reach, 0.2), 0.008, 0.05))


def _material(name):
    import yourdfpy as yd

    return yd.Material(name=name, color=yd.Color(rgba=np.array(_COLORS[name])))


def _visual(origin, shape, material):
    import yourdfpy as yd

    kind = type(shape).__name__.lower()
    return yd.Visual(origin=origin, geometry=yd.Geometry(**{kind: shape}), material=_material(material))


def _segment(p, r: float, material: str) -> list:
    """A cylinder from the link origin to the point p [3] of the link."""
    import yourdfpy as yd

    p = np.asarray(p, dtype=float)
    length = float(np.linalg.norm(p))
    if length < 1e-9:
        return []
    z = p / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = p / 2
    return [_visual(T, yd.Cylinder(radius=r, length=length), material)]


def _joint_visual(jtype: str, r: float, lo: float, hi: float) -> list:
    """Revolute: a cylinder along the axis; prismatic: a square rod of the stroke, behind the origin."""
    import yourdfpy as yd

    if jtype == "revolute":
        housing = yd.Cylinder(radius=clearance.HOUSING_RADIUS * r, length=clearance.HOUSING_LENGTH * r)
        return [_visual(np.eye(4), housing, clearance.HOUSING_MATERIAL)]
    stroke = max(hi - lo, 2.0 * r)
    return [
        _visual(transform(p=[0.0, 0.0, -stroke / 2]), yd.Box(size=np.array([1.4 * r, 1.4 * r, stroke])), "manip_joint")
    ]


def _inertial(j):
    import yourdfpy as yd

    if j.mass is None:
        return yd.Inertial(origin=np.eye(4), mass=DEFAULT_MASS, inertia=DEFAULT_INERTIA * np.eye(3)), True
    com = np.zeros(3) if j.com is None else np.array(j.com)
    inertia = np.zeros((3, 3)) if j.inertia is None else np.array(j.inertia)
    return yd.Inertial(origin=transform(p=com), mass=j.mass, inertia=inertia), False


def _dynamics(j):
    """Motor friction reflected to the joint: damping G^2 B, friction |G| (Tc+ - Tc-) / 2."""
    import yourdfpy as yd

    if j.motor is None:
        return None
    m = j.motor
    return yd.Dynamics(damping=m.gear**2 * m.viscous, friction=abs(m.gear) * (m.coulomb[0] - m.coulomb[1]) / 2)


#: largest entry-wise |Pinocchio FK - DH product| [m, per metre of the robot's size] that a model built
#: from a table may show (:func:`check_model`); a faithful conversion gives ~1e-15
FK_TOL = 1e-9
CHECK_NAMED = 2  #: named configurations of a table that :func:`check_model` compares at (the first ones)
_PATTERN = np.array([0.7, -1.3, 2.1, -0.4, 1.7, -2.6, 0.2, -0.9])  # check configurations, rad (x 0.2: m)


def fk_error(table: DHTable, model: pin.Model, Q: np.ndarray) -> tuple[float, np.ndarray, str]:
    """(largest |FK - DH product| entry, the configuration, the frame) over the configurations Q [N x n]
    and the frames ``link0`` .. ``link{n}`` and ``tool`` of a model built from ``table``. A NaN counts as
    infinitely far."""
    data = model.createData()
    names = link_names(table) + ["tool"]
    ids = [model.getFrameId(name) for name in names]
    worst, where = -1.0, (Q[0], names[0])
    for q in Q:
        pin.framesForwardKinematics(model, data, q)
        got = np.array([data.oMf[fid].homogeneous for fid in ids])
        err = np.abs(got - np.array(table.frames(q))).max(axis=(1, 2))
        err[np.isnan(err)] = math.inf
        k = int(np.argmax(err))
        if err[k] > worst:
            worst, where = float(err[k]), (q, names[k])
    return worst, where[0], where[1]


def check_configurations(table: DHTable, model: pin.Model) -> np.ndarray:
    """The configurations [N x n] at which :func:`check_model` compares: zero, the table's first
    :data:`CHECK_NAMED` named configurations, and two inside the joint limits."""
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    scale = np.array([1.0 if j.revolute else 0.2 for j in table.joints])
    pattern = np.resize(_PATTERN, table.n) * scale
    named = list(table.configurations.values())[:CHECK_NAMED]
    rows = [np.zeros(table.n), *(np.array(q) for q in named)]
    rows += [np.clip(pattern, lo, hi), np.clip(-0.5 * pattern[::-1], lo, hi)]
    return np.array(rows)


def check_model(table: DHTable, model: pin.Model) -> float:
    """Refuse a model whose FK is not the table's DH product (to :data:`FK_TOL` per metre of size) at
    :func:`check_configurations`; returns the largest difference found.

    Raises:
        DHTableError: naming the table, the configuration, the frame and the difference.
    """
    worst, q, frame = fk_error(table, model, check_configurations(table, model))
    size = 1.0 + sum(abs(j.a) + abs(j.d) for j in table.joints)
    size += float(np.abs(table.base[:3, 3]).sum() + np.abs(table.tool[:3, 3]).sum())
    if not worst <= FK_TOL * size:
        raise DHTableError(
            None,
            "table",
            table.name or "dh_robot",
            f"the model built from it is not its DH product: frame {frame} differs by {worst:.3g} at q = "
            f"{np.array2string(np.asarray(q), precision=4, threshold=12)} (tolerance {FK_TOL * size:.3g})",
        )
    return worst


def check_round_trip(table: DHTable, xml: str | None = None, n: int = 100, seed: int = 0) -> float:
    """Largest |Pinocchio FK of the URDF - the DH product| over ``n`` random configurations.

    Compared entry by entry on the 4x4 poses of every DH frame (``link0`` .. ``link{n}``) and the
    tool, at configurations drawn uniformly within the joint limits (the written defaults where the
    table has none). A faithful conversion gives ~1e-15.
    """
    n = _checks.integer(n, "n", 0, MAX_SAMPLES)
    rng = _checks.rng(seed)
    model = load(from_dh(table) if xml is None else xml, inertia_check=table.inertia_check)
    Q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit, size=(n, table.n))
    return fk_error(table, model, Q)[0] if n else 0.0
