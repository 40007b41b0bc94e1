"""The one-way layers (README, "Architecture"): the import-linter contract and ruff's
import-outside-top-level rule run here, so a new back-edge or a hidden internal import fails CI."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

try:
    import tomllib
except ImportError:  # Python 3.10: mypy's dependency
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _run(*cmd: str) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_the_import_linter_contract_is_kept():
    out = _run(str(BIN / "lint-imports"), "--no-cache")
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "1 kept, 0 broken" in out.stdout


def test_imports_sit_at_the_top_but_for_the_declared_exceptions():
    out = _run(str(BIN / "ruff"), "check", "--select", "PLC0415,TID253", "manip")
    assert out.returncode == 0, out.stdout[-4000:]


def test_the_type_checker_is_clean_on_manip(pytestconfig):
    """mypy on manip, incremental in the test cache when there is one (.pytest_cache/d/mypy): a fresh
    clone checks everything (~50 s of CPU), a later run only what changed and what depends on it (~3 s)."""
    cache = getattr(pytestconfig, "cache", None)  # None under -p no:cacheprovider
    flags = ["--cache-dir", str(cache.mkdir("mypy"))] if cache is not None else ["--no-incremental"]
    out = _run(str(BIN / "mypy"), *flags)
    assert out.returncode == 0, out.stdout[-4000:]


def test_the_readme_states_the_layers_of_the_contract():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"][0]
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"## Architecture\n.*?From the top:\n\n```text\n(.*?)```", readme, re.S).group(1)
    assert block.split("\n")[:-1] == config["layers"]
    modules = {p.stem if p.suffix else p.name for p in (ROOT / "manip").iterdir() if p.suffix == ".py" or p.is_dir()}
    modules -= {"__init__", "__pycache__", "robots", "py"}
    named = {m.strip() for layer in config["layers"] for m in layer.split("|")}
    assert modules <= named, f"modules in no layer: {sorted(modules - named)}"
    tree = re.search(r"## Architecture\n.*?```text\n(.*?)```", readme, re.S).group(1)
    listed = {m.group(1) for m in re.finditer(r"^  (\w+)(?:/|\.py)", tree, re.M)}
    assert listed - {"__init__"} == modules, "the README's tree and manip/ differ"


def test_a_back_edge_breaks_the_contract(tmp_path):
    """The contract can fail: a copy of the package where spatial imports robot is refused."""
    import shutil

    pkg = tmp_path / "manip"
    shutil.copytree(ROOT / "manip", pkg, ignore=shutil.ignore_patterns("__pycache__", "robots"))
    target = pkg / "spatial" / "angles.py"
    target.write_text(target.read_text() + "\nfrom ..robot import Robot  # a back-edge\n")
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    out = subprocess.run(
        [str(BIN / "lint-imports"), "--no-cache"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
        env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin"},
    )
    assert out.returncode != 0
    assert "manip.spatial is not allowed to import manip.robot" in out.stdout


# Private attributes read on objects other than self: os._exit, a class's own instances, and toppra's
# parametrizer output (no public accessor for its grid). Nothing reads a Robot's private state.
_PRIVATE_READS_ALLOWED = {
    ("viewer/loopback.py", "os._exit"),
    ("cli/app.py", "os._exit"),  # the console script's end: the exit status survives a late signal
    ("cli/app.py", "atexit._run_exitfuncs"),  # ... after the exit handlers ran
    ("errors.py", "sys._getframe"),  # errors.entry_point walks the stack (only while an error is built)
    ("cli/args.py", "parser._actions"),  # refuse_empty walks a parser's arguments (no public list)
    ("trajectory/core.py", "other._c"),
    ("trajectory/core.py", "other._breaks"),
    ("trajectory/timeopt/solvers.py", "path._traj"),
    ("trajectory/timeopt/solvers.py", "geometric._traj"),
    ("trajectory/timeopt/solvers.py", "out._ss"),
    ("trajectory/timeopt/solvers.py", "out._velocities"),
    ("trajectory/timeopt/solvers.py", "out._ts"),
    ("trajectory/timeopt/solvers.py", "out._us"),
}


def test_modules_use_public_seams_not_private_attributes():
    import ast

    found = set()
    for path in (ROOT / "manip").rglob("*.py"):
        rel = path.relative_to(ROOT / "manip").as_posix()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
                owner = ast.unparse(node.value)
                if owner not in ("self", "cls"):
                    found.add((rel, f"{owner}.{node.attr}"))
    assert found <= _PRIVATE_READS_ALLOWED, sorted(found - _PRIVATE_READS_ALLOWED)
    source = "".join(p.read_text() for p in (ROOT / "manip").rglob("*.py"))
    assert not re.search(
        r"__dict__\s*\[|__dict__\.(setdefault|get|update)|setattr\(robot", source
    )  # no caches poked in


def test_public_modules_keep_their_first_names():
    """manip.frames, manip.plot and manip.demo moved into spatial/, viewer/ and cli/: the first
    names import the same module objects, by attribute and by import statement."""
    import importlib

    import manip

    for old, new in {"frames": "spatial.frames", "plot": "viewer.plot", "demo": "cli.demo"}.items():
        real = importlib.import_module(f"manip.{new}")
        assert importlib.import_module(f"manip.{old}") is real is getattr(manip, old)
        assert real.__spec__.name == f"manip.{new}"  # the alias leaves the module's own spec alone
    from manip.frames import FrameGraph

    from manip.spatial import FrameGraph as same

    assert FrameGraph is same


def _private_imports(root: Path) -> list[str]:
    """``from x import _name`` of a manip module's private name, anywhere under ``root``."""
    import ast

    found = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("manip")):
                found += [
                    f"{path.relative_to(root)}:{node.lineno}: {a.name}"
                    for a in node.names
                    if a.name.startswith("_") and not a.name.startswith("__")
                ]
    return found


#: a function whose body (its docstring not counted) is longer than this says why at its top, in a
#: comment that reads "... on purpose: <why>" (HABITS: short orchestrators)
LONG_FUNCTION = 60


def _long_functions(root: Path) -> list[str]:
    import ast

    found = []
    for path in sorted(root.rglob("*.py")):
        lines = path.read_text().splitlines()
        for fn in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            body = fn.body
            doc = isinstance(body[0], ast.Expr) and isinstance(getattr(body[0], "value", None), ast.Constant)
            start = body[1].lineno if doc and len(body) > 1 else body[0].lineno
            top = lines[(body[0].end_lineno if doc else fn.lineno) : start + 3]
            if fn.end_lineno - start + 1 > LONG_FUNCTION and not any("on purpose:" in line for line in top):
                found.append(f"{path.relative_to(root)}:{fn.lineno} {fn.name}: {fn.end_lineno - start + 1} lines")
    return found


def test_no_module_imports_another_modules_private_names():
    """A leading underscore keeps a name to its module: another module that needs it asks for a public
    seam (HABITS: private stays private). A module bound under a private alias (``from . import view
    as _view``) is fine."""
    assert not _private_imports(ROOT / "manip")


def test_long_functions_say_why():
    assert not _long_functions(ROOT / "manip")


def test_both_checks_can_fail(tmp_path):
    body = "".join(f"    x{i} = {i}\n" for i in range(LONG_FUNCTION + 1))
    (tmp_path / "long.py").write_text(
        f'def f():\n    """Doc."""\n{body}\n\ndef g():\n    # short on purpose: no\n    pass\n'
    )
    (tmp_path / "private.py").write_text("from .long import _hidden\nfrom . import view as _view\n")
    assert _long_functions(tmp_path) == ["long.py:1 f: 61 lines"]
    assert _private_imports(tmp_path) == ["private.py:1: _hidden"]
