"""Saved-page benchmark: the size of the Puma's and the Panda's teach and animation pages, and the
time until the teach page is usable in headless Chromium (its scene handled and its panel ready),
the median of three loads.

    python benchmarks/bench_pages.py [ROBOT ...]

Chromium at /usr/bin/chromium (or on PATH) and Playwright are needed; without them the sizes alone
are reported. Under load the load times grow (the page is parsed and rendered on the CPU: swiftshader).
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

from _harness import print_rows, write

from manip import Robot
from manip import trajectory as tr
from manip.viewer import Viewer

ROBOTS = ("puma560", "panda")
LOADS = 3


def _pages(name: str, folder: Path) -> dict[str, Path]:
    robot = Robot.load(name)
    with Viewer(robot, verbose=False) as viewer:
        if robot.table is not None:
            viewer.show_frames()
        (folder / f"{name}_teach.html").write_text(viewer.teach())
        viewer.play(tr.quintic(robot.home(), robot.random_q(1), 4.0), fps=30)
        (folder / f"{name}_animation.html").write_text(viewer.static_html())
    return {"teach": folder / f"{name}_teach.html", "animation": folder / f"{name}_animation.html"}


def _usable(path: Path) -> list[float] | None:
    """Seconds from navigation until the teach panel is ready, per load (None: no browser)."""
    try:
        from playwright.sync_api import sync_playwright

        from tests.support import browser as _browser
    except ImportError:
        return None
    exe = _browser.find_chromium()
    if exe is None:
        return None
    out = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=_browser.PLAYWRIGHT_ARGS)
        try:
            for _ in range(LOADS):
                page = browser.new_page(viewport={"width": 1024, "height": 768})
                t0 = time.perf_counter()
                page.goto(path.resolve().as_uri(), timeout=600_000)
                page.wait_for_function("window.manipTeach !== undefined", timeout=600_000, polling=20)
                out.append(time.perf_counter() - t0)
                page.close()
        finally:
            browser.close()
    return out


def run(robots=ROBOTS) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in robots:
            pages = _pages(name, Path(tmp))
            row: dict = {"name": f"page {name}"}
            for kind, path in pages.items():
                row[f"{kind}_MB"] = round(path.stat().st_size / 1e6, 2)
            times = _usable(pages["teach"])
            if times is not None:
                median = statistics.median(times)
                row["manip"] = {"median": median, "p90": max(times), "n": len(times)}
                row["teach_usable_s"] = round(median, 2)
            rows.append(row)
    return rows


if __name__ == "__main__":
    rows = run(tuple(sys.argv[1:]) or ROBOTS)
    print_rows("saved pages (size; teach page usable in headless Chromium)", rows)
    print(write("pages", rows))
