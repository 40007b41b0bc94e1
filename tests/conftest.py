"""Shared test set-up: a fixed-seed hypothesis profile (reproducible property tests), the order the
test files are handed to the pytest-xdist workers in, and one numba compile per kernel across them."""

import os
from pathlib import Path

from hypothesis import HealthCheck, settings

# sympy's expression cache (1000 entries by default) is too small for the Puma's determinants: their
# simplification recomputes what it evicted (the modified-DH Puma's det: 28.8 s -> 23.4 s of CPU).
os.environ.setdefault("SYMPY_CACHE_SIZE", "50000")

settings.register_profile(
    "manip",
    derandomize=True,  # fixed seed: every run draws the same examples
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    max_examples=200,
)
settings.load_profile("manip")

ROOT = Path(__file__).resolve().parents[1]

# `make test` runs `pytest -n 2 --dist loadfile --no-loadscope-reorder`: each worker takes the next
# file of this order when it runs low. The demo's file comes first (its first run compiles the sphere
# checker, the search and the IK kernels: minutes on a cold numba cache); the long files that compile
# none of those follow, so the second worker spends those minutes on them rather than compiling the
# same kernels a second time or waiting for them; then the other long files (longest first), so that
# the end of the run is the short files and neither worker idles while the other finishes a long one.
FIRST = [
    "tests/cli/test_cli.py",
    # no sphere or search kernel
    "tests/test_layers.py",
    "tests/symbolic/test_symbolic.py",
    "tests/viewer/test_viewer_browser.py",
    "tests/viewer/test_teach.py",
    "tests/viewer/test_page_injection.py",
    "tests/test_notebooks.py",
    "tests/urdf/test_urdf.py",
    "tests/viewer/test_labels.py",
    "tests/viewer/test_viewer.py",
    # the other long ones, longest first (CPU seconds of 2026-12-18, warm numba cache; a browser
    # page's wall time is several times its CPU: those files go before files of the same CPU)
    "tests/ik/test_batch_ik_spheres.py",  # 35 s on a fresh clone: the IK kernel and Tiago's sphere fit
    "tests/planning/test_certify.py",
    "tests/hardening/test_hardening.py",
    "tests/workspace/test_maps.py",
    "tests/hardening/test_interrupted_outputs.py",
    "tests/test_readme.py",
    "tests/collision/test_spheres_conservative.py",
    "tests/viewer/test_page_size.py",
    "tests/planning/test_simplify_checks.py",
    "tests/spatial/test_rotation.py",
    "tests/ik/test_ik.py",
    "tests/collision/test_shallow.py",
    "tests/symbolic/test_hostile_expressions.py",
    "tests/planning/test_fast_certify.py",
    "tests/viewer/test_spheres_view.py",
    "tests/hardening/test_input_files.py",
    "tests/robot/test_robot.py",
    "tests/identify/test_identify.py",
    "tests/collision/test_sphere_kernel.py",
    "tests/collision/test_point_cloud.py",
]


def pytest_configure(config):
    """In an xdist worker: one compile per cached numba kernel across the workers (compile_lock)."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        from tests.support import compile_lock

        compile_lock.install(ROOT)


def pytest_collection_modifyitems(session, config, items):
    """The files of :data:`FIRST` first, in its order; the others after them, in collection order."""
    rank = {name: i for i, name in enumerate(FIRST)}
    root = Path(str(config.rootpath))

    def key(item):
        try:
            rel = Path(str(item.path)).resolve().relative_to(root).as_posix()
        except ValueError:
            return len(FIRST)
        return rank.get(rel, len(FIRST))

    items.sort(key=key)  # stable: within a file, and among the other files, nothing moves


def pytest_sessionfinish(session, exitstatus):
    """Close the Chromium the browser tests shared (tests/support/browser.shared), if one was started."""
    import sys

    browser = sys.modules.get("tests.support.browser")
    if browser is not None:
        browser.close_shared()
