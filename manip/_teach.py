"""The teach page (private; built by :meth:`manip.viewer.Viewer.teach`): a saved MeshCat page plus a
panel of joint sliders whose forward kinematics runs in the page, from the model's kinematic tree
exported by Python (joint placements, axes, types; the visuals' placements). No server is needed.

The page's FK is Pinocchio's recursion oMi = oMi[parent] M_i X_i(q_i) with X_i a rotation about (or
a translation along) the joint's axis; the pose readout keeps the full-precision matrix in the
``data-pose`` attribute of ``#pose`` (row-major), for tests and for copying.
"""

from __future__ import annotations

import json
from pathlib import Path

_PANEL = (Path(__file__).with_name("teach_panel.html")).read_text(encoding="utf-8")  # the panel's HTML, CSS and JS


def page(static_html: str, kinematics: dict) -> str:
    """The teach page: ``static_html`` (a saved MeshCat page) with the slider panel and its FK."""
    panel = _PANEL.replace("__KINEMATICS__", json.dumps(kinematics).replace("</", "<\\/"))
    return static_html.replace("</body>", panel + "</body>") if "</body>" in static_html else static_html + panel


__all__ = ["page"]
