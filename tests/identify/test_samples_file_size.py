"""A samples file over the bound is refused before it is read (issue 30, bad input), under a memory limit."""

from __future__ import annotations

from tests.support.limited import limited


def test_an_oversized_samples_file_is_refused_within_a_memory_limit(tmp_path):
    path = tmp_path / "huge.csv"
    code = f"""
from manip import Robot, identify
from manip.errors import ManipError
from manip.identify.data import MAX_FILE_BYTES
with open({str(path)!r}, "wb") as f:
    f.truncate(MAX_FILE_BYTES + 1)  # sparse: no disk, no memory
try:
    identify.read_samples(Robot.load("planar2"), {str(path)!r})
except ManipError as e:
    print("refused", type(e).__name__, "samples file" in str(e))
"""
    out = limited(code, timeout=120, memory=1 << 30)
    assert out.split() == ["refused", out.split()[1], "True"], out
