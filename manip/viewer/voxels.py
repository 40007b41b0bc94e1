"""The workspace page: a :class:`~manip.workspace.ReachabilityMap`'s voxels in MeshCat, drawn so that
the robot stays visible and the colours read (``manip workspace`` writes it).

* the voxels are translucent points coloured by the reachability index (viridis: dark for few of the
  map's orientations reached, yellow for all of them), in one point cloud;
* a cut-away plane the user moves: a panel in the page (an axis, a slider, "cut away" or "slab")
  shows only the voxels on one side of the plane (or within one voxel layer of it), by reordering the
  cloud along the axis and drawing a range of it (three.js ``setDrawRange``: nothing is re-sent);
* a colour legend (the index, and the number of orientations it stands for);
* the floor: voxels whose centre lies below the robot's base (:func:`floor_height`) are not drawn,
  a translucent floor is drawn where the base stands, and the legend says both.

Example (the page itself needs a Viewer, which starts a MeshCat server: skipped here):
    >>> from manip import Robot, workspace
    >>> robot = Robot.load("puma560")
    >>> floor_height(robot)  # the Puma's base link stands at z = 0
    0.0
    >>> m = workspace.reachability_map(robot, resolution=0.4, orientations=2, progress=False)
    >>> drawn = drawn_voxels(m, floor_height(robot))
    >>> below = (m.reachability > 0) & (m.centers[:, 2] < 0.0)  # reached, centre below the floor
    >>> bool((m.centers[drawn.indices][:, 2] >= 0.0).all()), drawn.below_floor == int(below.sum())
    (True, True)
    >>> from manip.viewer import Viewer
    >>> with Viewer(robot, verbose=False) as viewer:  # doctest: +SKIP
    ...     save_page(viewer, m, "puma560_reachability.html")
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._util.checks import positive
from .._util.io import write_atomic
from ..errors import ArgumentError, ArgumentTypeError
from . import drawing as _shapes
from .teach import script_json

if TYPE_CHECKING:
    from ..robot.robot import Robot
    from ..workspace import ReachabilityMap
    from .viewer import Viewer

#: the voxels' opacity in the page (the robot shows through them)
OPACITY = 0.55
#: the points' edge as a fraction of the voxel edge (gaps between them let the robot show)
POINT_FRACTION = 0.8
#: the colour map of the index (the same as :func:`manip.viewer.plot.reachability`'s)
CMAP = "viridis"
_TOL = 1e-9


def floor_height(robot: Robot) -> float:
    """The z [m, world] where the robot's base stands: the lowest origin of the frames fixed to the
    world (the base link; its base transform included), 0 when there is none."""
    model = robot.model
    z = [float(f.placement.translation[2]) for f in list(model.frames)[1:] if f.parentJoint == 0]
    return min(z) if z else 0.0


@dataclass(frozen=True)
class DrawnVoxels:
    """What the page draws of a map: the indices [K] of the voxels drawn (reached, index above the
    threshold, centre not below the floor), the floor height [m] (None for a planar map: no floor is
    applied in its plane) and the number of reached voxels left out below the floor."""

    indices: np.ndarray
    floor: float | None
    below_floor: int


def drawn_voxels(map: ReachabilityMap, floor: float | None, min_reachability: float = 0.0) -> DrawnVoxels:
    """The voxels the page draws: index above ``min_reachability``, centre z >= ``floor`` [m]
    (``floor=None``, or a planar map: no floor)."""
    reached = map.reachability > float(min_reachability)
    if floor is None or map.planar:
        return DrawnVoxels(np.flatnonzero(reached), None, 0)
    above = map.centers[:, 2] >= float(floor) - _TOL
    return DrawnVoxels(np.flatnonzero(reached & above), float(floor), int((reached & ~above).sum()))


def show(
    viewer: Viewer,
    map: ReachabilityMap,
    min_reachability: float = 0.0,
    floor: float | None | bool = True,
    opacity: float = OPACITY,
    name: str = "reachability",
) -> dict:
    """Draw ``map``'s voxels in ``viewer`` (live, and kept by its saved page) as translucent points
    coloured by their index, and the floor where the robot's base stands; returns the page's legend
    data (see :func:`page`).

    Args:
        floor: True: at :func:`floor_height` (voxels below it are not drawn); a height [m, world];
            None or False: no floor (every reached voxel drawn).
        opacity: of the voxels, in (0, 1].
    """
    import meshcat.geometry as g
    from matplotlib import colormaps

    if not hasattr(map, "reachability") or not hasattr(map, "centers"):
        raise ArgumentTypeError("map", "a manip.workspace.ReachabilityMap", type(map).__name__, map)
    opacity = float(positive(opacity, "opacity"))
    if opacity > 1.0:
        raise ArgumentError(argument="opacity", value=opacity, expected="an opacity in (0, 1]")
    z_floor = floor_height(viewer.robot) if floor is True else (None if floor is False or floor is None else floor)
    drawn = drawn_voxels(map, None if z_floor is None else _height(z_floor), min_reachability)
    P = map.centers[drawn.indices]
    colors = colormaps[CMAP](map.reachability[drawn.indices])[:, :3]
    geometry = g.PointsGeometry(P.T.astype(np.float32), colors.T.astype(np.float32))
    material = _translucent_points(POINT_FRACTION * float(map.resolution), opacity)
    root = viewer.meshcat[f"maps/{name}"]
    root.delete()
    root["voxels"].set_object(g.Points(geometry, material))
    if drawn.floor is not None:
        extent = 2.2 * _shapes.reach(viewer.robot)
        slab = g.Box([extent, extent, 0.002])
        root["floor"].set_object(slab, g.MeshLambertMaterial(color=0x9A9A9A, opacity=0.45, transparent=True))
        root["floor"].set_transform(_shapes.translate_z(drawn.floor - 0.001))
    out = legend(map, drawn, name)
    out["floor_is_base"] = floor is True
    return out


def _height(z) -> float:
    """A finite height [m] (any sign): the floor."""
    z = float(z)
    if not np.isfinite(z):
        raise ArgumentError(argument="floor", value=z, expected="a finite height [m] or True/None")
    return z


def legend(map: ReachabilityMap, drawn: DrawnVoxels, name: str = "reachability") -> dict:
    """The page's data: the node of the cloud, the colour map's stops, the counts, the floor, the
    grid's extent per axis (for the slider) and the resolution."""
    from matplotlib import colormaps

    cmap = colormaps[CMAP]
    stops = ["#" + "".join(f"{int(round(255 * c)):02x}" for c in cmap(x)[:3]) for x in np.linspace(0.0, 1.0, 11)]
    P = map.centers[drawn.indices]
    lo = P.min(axis=0) if len(P) else np.zeros(3)
    hi = P.max(axis=0) if len(P) else np.zeros(3)
    return {
        "node": ["meshcat", "maps", name, "voxels", "<object>"],
        "robot": str(map.robot),
        "task": str(map.task),
        "orientations": int(map.orientations),
        "resolution": float(map.resolution),
        "drawn": int(len(drawn.indices)),
        "reached": int((map.reachability > 0).sum()),
        "floor": drawn.floor,
        "below_floor": drawn.below_floor,
        "stops": stops,
        "lower": [float(x) for x in lo],
        "upper": [float(x) for x in hi],
        "planar": bool(map.planar),
        "floor_is_base": False,
    }


def page(static_html: str, data: dict) -> str:
    """The workspace page: ``static_html`` (a saved MeshCat page) with the legend and the cut-away
    panel. ``data`` travels as inert JSON (:func:`manip.viewer.teach.script_json`); the panel writes
    every text as text nodes."""
    panel = _PANEL.replace("__DATA__", script_json(data))
    return static_html.replace("</body>", panel + "</body>") if "</body>" in static_html else static_html + panel


def save_page(
    viewer: Viewer,
    map: ReachabilityMap,
    path: str | os.PathLike,
    force: bool = False,
    **options,
) -> Path:
    """Draw ``map`` (:func:`show`, ``options`` passed on) and write the workspace page to ``path``
    atomically (an existing file replaced only with ``force=True``); returns the path."""
    data = show(viewer, map, **options)
    return write_atomic(path, page(viewer.static_html(), data), force=force)


def _translucent_points(size: float, opacity: float):
    """meshcat-python's PointsMaterial with three.js's opacity and transparency (its own has neither)."""
    import meshcat.geometry as g

    class TranslucentPoints(g.PointsMaterial):
        def lower(self, object_data):
            out = super().lower(object_data)
            out.update({"transparent": opacity < 1.0, "opacity": opacity, "depthWrite": opacity >= 1.0})
            return out

    return TranslucentPoints(size=size)


# The panel: a legend (gradient, ticks as orientations reached, the counts and the floor) and the
# cut-away (axis, side or slab, position). The cloud is reordered along the chosen axis once per axis
# change, then a slider move only sets the geometry's draw range.
_PANEL = """
<style>
#manip-voxels { position: absolute; left: 10px; bottom: 10px; z-index: 10; width: 360px;
  background: rgba(255,255,255,0.92); border-radius: 6px; padding: 8px 10px; font: 12px sans-serif; color: #111; }
#manip-voxels .bar { height: 14px; border: 1px solid #444; margin: 4px 0 2px 0; }
#manip-voxels .ticks { display: flex; justify-content: space-between; font-size: 11px; }
#manip-voxels .row { margin-top: 6px; }
#manip-voxels input[type=range] { width: 200px; vertical-align: middle; }
#manip-voxels .note { font-size: 11px; color: #333; margin-top: 4px; }
</style>
<div id="manip-voxels"></div>
<script type="application/json" id="manip-voxels-data">__DATA__</script>
<script>
(function () {
  const data = JSON.parse(document.getElementById("manip-voxels-data").textContent);
  const box = document.getElementById("manip-voxels");
  function el(tag, text, parent, cls) {
    const e = document.createElement(tag);
    if (text !== null) e.textContent = text;
    if (cls) e.className = cls;
    (parent || box).appendChild(e);
    return e;
  }
  const n = data.orientations;
  const fixed = (v) => (Math.abs(v) < 5e-4 ? 0 : v).toFixed(3);  // no "-0.000"
  el("b", "Reachability index");
  el("div", "colour = fraction of the " + n + " tool orientation(s) IK reached at the voxel (" +
     data.task + " task, " + data.resolution + " m voxels)", null, "note");
  const bar = el("div", null, null, "bar");
  bar.style.background = "linear-gradient(to right, " + data.stops.join(", ") + ")";
  const ticks = el("div", null, null, "ticks");
  const marks = n <= 5 ? Array.from({length: n + 1}, (_, k) => k / n) : [0, 0.25, 0.5, 0.75, 1];
  for (const x of marks) {  // each tick with the count it stands for where that is a whole number
    const k = x * n, whole = Math.abs(k - Math.round(k)) < 1e-9;
    el("span", +x.toFixed(2) + (whole ? " (" + Math.round(k) + "/" + n + ")" : ""), ticks);
  }
  el("div", "1 = dexterous (every orientation); unreached voxels are not drawn.", null, "note");
  const counts = data.drawn + " of " + data.reached + " reached voxels drawn";
  const floor = data.floor === null ? "; no floor (planar map)" :
    "; " + data.below_floor + " below the floor (z < " + fixed(data.floor) +
    (data.floor_is_base ? " m, where the base stands" : " m") + "; drawn grey) not drawn";
  el("div", counts + floor + ".", null, "note").id = "manip-voxels-counts";
  // the cut-away
  const row = el("div", null, null, "row");
  el("span", "cut ", row);
  const axis = el("select", null, row);
  axis.id = "manip-voxels-axis";
  for (const a of ["x", "y", "z"]) { const o = el("option", a, axis); o.value = a; }
  axis.value = data.planar ? "x" : "y";
  const mode = el("select", null, row);
  mode.id = "manip-voxels-mode";
  for (const [v, t] of [["below", "show <= plane"], ["above", "show >= plane"], ["slab", "slab (one layer)"],
                        ["all", "show all"]]) { const o = el("option", t, mode); o.value = v; }
  const row2 = el("div", null, null, "row");
  const slider = el("input", null, row2);
  slider.type = "range"; slider.id = "manip-voxels-plane";
  const readout = el("span", "", row2);
  readout.id = "manip-voxels-readout";
  let order = null, keys = null, cloud = null, orig = null;
  function points() {
    if (typeof viewer === "undefined" || !viewer.scene_tree) return null;
    const o = viewer.scene_tree.find(data.node).object;
    return o && o.isPoints ? o : null;
  }
  function sortAlong(a) {  // reorder the cloud's buffers along axis a (from the copy kept at load)
    const g = cloud.geometry, pos = g.attributes.position, col = g.attributes.color, m = pos.count;
    const idx = Array.from({length: m}, (_, i) => i);
    idx.sort((i, j) => orig.p[3 * i + a] - orig.p[3 * j + a]);
    keys = new Float64Array(m);
    idx.forEach((s, d) => {
      for (let c = 0; c < 3; c++) {
        pos.array[3 * d + c] = orig.p[3 * s + c];
        col.array[3 * d + c] = orig.c[3 * s + c];
      }
      keys[d] = orig.p[3 * s + a];
    });
    pos.needsUpdate = true; col.needsUpdate = true;
    order = a;
  }
  function lowerBound(v) { let lo = 0, hi = keys.length; while (lo < hi) { const m = (lo + hi) >> 1;
    if (keys[m] < v) lo = m + 1; else hi = m; } return lo; }
  function configure() {
    const a = "xyz".indexOf(axis.value);
    const r = data.resolution;
    slider.min = data.lower[a] - r; slider.max = data.upper[a] + r; slider.step = r / 4;
    return a;
  }
  function apply() {
    if (!cloud) return;
    const a = "xyz".indexOf(axis.value), v = parseFloat(slider.value), h = data.resolution / 2 + 1e-9;
    if (order !== a) sortAlong(a);
    let start = 0, end = keys.length;
    if (mode.value === "below") end = lowerBound(v + 1e-9);
    if (mode.value === "above") start = lowerBound(v - 1e-9);
    if (mode.value === "slab") { start = lowerBound(v - h); end = lowerBound(v + h); }
    end = Math.max(start, end);
    cloud.geometry.setDrawRange(start, end - start);
    slider.disabled = mode.value === "all";
    readout.textContent = mode.value === "all" ? " all " + keys.length + " voxels" :
      " " + axis.value + " = " + fixed(v) + " m: " + (end - start) + " voxels shown";
    box.dataset.shown = String(end - start);
    viewer.set_dirty();
  }
  axis.addEventListener("change", () => {
    const a = configure();
    slider.value = String(0.5 * (data.lower[a] + data.upper[a]));
    apply();
  });
  mode.addEventListener("change", apply);
  slider.addEventListener("input", apply);
  const a0 = configure();
  slider.value = String(Math.min(Math.max(0, data.lower[a0]), data.upper[a0]));  // through the base
  (function wait() {
    const o = points();
    if (!o) { setTimeout(wait, 100); return; }
    cloud = o;
    orig = {p: Float32Array.from(o.geometry.attributes.position.array),
            c: Float32Array.from(o.geometry.attributes.color.array)};
    apply();
    box.dataset.ready = "1";
  })();
})();
</script>
"""

__all__ = ["DrawnVoxels", "drawn_voxels", "floor_height", "legend", "page", "save_page", "show"]
