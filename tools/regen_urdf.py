"""Regenerate urdf/NAME.urdf from urdf/NAME.dh.yaml (the tables are the source).

python tools/regen_urdf.py          # rewrite every generated URDF
python tools/regen_urdf.py --check  # exit 1 and list the URDFs that are out of date
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from manip._util.io import write_atomic  # noqa: E402
from manip.dh import DHTable  # noqa: E402
from manip.urdf import from_dh  # noqa: E402


def expected() -> dict[Path, str]:
    """{urdf path: the text the table generates} for every table in urdf/."""
    out = {}
    for table in sorted((ROOT / "urdf").glob("*.dh.yaml")):
        out[table.with_name(table.name[: -len(".dh.yaml")] + ".urdf")] = from_dh(DHTable.load(table))
    return out


def stale() -> list[Path]:
    return [p for p, text in expected().items() if not p.exists() or p.read_text() != text]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only report out-of-date files")
    args = parser.parse_args(argv)
    if args.check:
        bad = stale()
        for p in bad:
            print(f"out of date: {p.relative_to(ROOT)}")
        return 1 if bad else 0
    for path, text in expected().items():
        write_atomic(path, text, force=True)
        print(f"wrote {path.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
