"""Regenerate the README's pictures: docs/demo_animation.png (the demo's animation page in headless
Chromium, mid-motion), docs/demo_planning.png (its obstacle-avoidance page, mid-motion) and
docs/tracking.png (the demo's tracking plot), docs/demo_force.png (its force-control page, the tool
sliding on the table) and docs/force.png (the force step's plot).

    python tools/docs_pictures.py      # needs Chromium (Debian: apt-get install chromium)
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from manip.cli import demo  # noqa: E402
from tests.support import browser as _browser  # noqa: E402


def main() -> int:
    docs = ROOT / "docs"
    docs.mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        demo.run(quick=True, out=tmp)
        page = Path(tmp) / "puma560_animation.html"
        _browser.screenshot(page, docs / "demo_animation.png", size=(960, 600), seek=1.2)
        planning = Path(tmp) / "puma560_planning.html"
        _browser.screenshot(planning, docs / "demo_planning.png", size=(960, 600), seek=0.6)
        shutil.copy(Path(tmp) / "tracking.png", docs / "tracking.png")
        force = Path(tmp) / "puma560_force.html"
        _browser.screenshot(force, docs / "demo_force.png", size=(960, 600), seek=2.5)
        shutil.copy(Path(tmp) / "force.png", docs / "force.png")
    names = ("demo_animation.png", "demo_planning.png", "tracking.png", "demo_force.png", "force.png")
    print("wrote " + ", ".join(str(docs / n) for n in names))
    return 0


if __name__ == "__main__":
    sys.exit(main())
