"""matplotlib for manip's PNG figures (private): pyplot on the Agg backend unless a backend is already
chosen (a notebook's inline one is kept), and a figure written whole as a PNG. Shared by
:mod:`manip.viewer.plot` and :mod:`manip.identify.plot` (two layers apart: the identification sits
below the viewer)."""

from __future__ import annotations

import io
import sys
from pathlib import Path
from typing import Any

from .io import write_atomic
from .types import PathLike


def pyplot() -> Any:
    """matplotlib.pyplot, imported on first use (``import manip`` stays free of matplotlib)."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:  # a backend already chosen (a notebook's inline one) is kept
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def save_png(fig: Any, path: PathLike) -> Path:
    """The figure as a PNG at ``path``, written atomically (:func:`manip._util.io.write_atomic`),
    replacing a file there; the figure is closed either way."""
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    finally:
        pyplot().close(fig)
    return write_atomic(path, buf.getvalue(), force=True)
