"""A URDF's declared encoding and its <mimic> joints (issue 27).

``encoding="punycode"`` ended in a UnicodeError traceback: any encoding other than UTF-8, UTF-16,
ASCII and the Latin ones is now refused naming it, before decoding. ``<mimic>`` was ignored silently:
Pinocchio 4's ``mimic=True`` would remove the coordinate (and change every joint-space size, the
Panda's nq 9 -> 8), so a mimic joint stays an independent joint and a MimicWarning names it and its
leader once per file.
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from manip import Robot
from manip.errors import MimicWarning, URDFError
from manip.urdf import load
from manip.urdf.read import ENCODINGS

BODY = """<robot name="r"><link name="base"/><link name="l1"/><link name="l2"/>
<joint name="j1" type="prismatic"><parent link="base"/><child link="l1"/><axis xyz="1 0 0"/>
<limit lower="0" upper="0.04" effort="10" velocity="0.2"/></joint>
<joint name="j2" type="prismatic"><parent link="base"/><child link="l2"/><axis xyz="-1 0 0"/>
<limit lower="0" upper="0.04" effort="10" velocity="0.2"/>{mimic}</joint></robot>"""


def body(mimic: str = "") -> str:
    return BODY.format(mimic=mimic)


@pytest.mark.parametrize(
    "encoding", ["punycode", "idna", "rot13", "base64", "utf-7", "cp037", "bogus-enc", "", "x" * 41]
)
def test_an_unsupported_declared_encoding_is_refused_naming_it(tmp_path, encoding):
    path = tmp_path / "r.urdf"
    path.write_bytes(f'<?xml version="1.0" encoding="{encoding}"?>\n'.encode() + body().encode())
    with pytest.raises(URDFError, match=r"encoding .* in the XML declaration is not supported.*save the file as UTF-8"):
        load(path)
    with pytest.raises(URDFError, match="not supported"):
        Robot.from_urdf(path.read_bytes())


@pytest.mark.parametrize("encoding", ["UTF-8", "utf8", "UTF-16", "US-ASCII", "ISO-8859-1", "latin-1", "windows-1252"])
def test_the_supported_encodings_load_the_same_model(tmp_path, encoding):
    text = f'<?xml version="1.0" encoding="{encoding}"?>\n' + body().replace(
        'name="r"', 'name="r\u00e9"' if "ASCII" not in encoding else 'name="r"'
    )
    data = text.encode(encoding)
    path = tmp_path / "r.urdf"
    path.write_bytes(data)
    model = load(path)
    reference = pin.buildModelFromXML(body())  # Pinocchio on the text as given (UTF-8)
    assert model.nq == reference.nq == 2 and list(model.names) == list(reference.names)
    assert len(ENCODINGS) == 8


def test_bytes_that_do_not_decode_in_the_declared_encoding_are_refused():
    data = b'<?xml version="1.0" encoding="ascii"?>\n' + body().replace("base", "b\xc3\xa4se").encode()
    with pytest.raises(URDFError, match=r"not ascii text \(byte \d+\)"):
        load(data)


def test_a_mimic_joint_is_an_independent_joint_and_a_warning_names_it():
    xml = body('<mimic joint="j1" multiplier="-1" offset="0.01"/>')
    with pytest.warns(MimicWarning, match=r"independent joints.*'j2' = -1 x 'j1' \+ 0.01") as record:
        robot = Robot.from_urdf(xml)
    assert len([w for w in record if w.category is MimicWarning]) == 1  # once per file
    assert robot.model.nq == pin.buildModelFromXML(xml).nq == 2  # both coordinates kept, as Pinocchio's default
    assert pin.buildModelFromXML(xml, mimic=True).nq == 1  # what modelling it would change
    q = np.array([0.02, 0.0])  # not coupled: the caller keeps j2 = -j1 + 0.01 if they want it
    assert robot.within_limits(q)


def test_a_mimic_of_a_missing_joint_is_named_and_a_file_without_mimic_is_silent():
    with pytest.warns(MimicWarning, match=r"'j2' mimics 'nope', which is not another moving joint"):
        load(body('<mimic joint="nope"/>'))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load(body())


def test_many_mimic_joints_give_one_bounded_warning():
    joints = "".join(
        f'<link name="m{i}"/><joint name="m{i}" type="prismatic"><parent link="base"/><child link="m{i}"/>'
        f'<axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/><mimic joint="j1"/></joint>'
        for i in range(40)
    )
    with pytest.warns(MimicWarning) as record:
        load(body().replace("</robot>", joints + "</robot>"))
    (w,) = [w for w in record if w.category is MimicWarning]
    assert "and 36 more" in str(w.message) and len(str(w.message)) < 1000


def test_the_mimic_warning_is_said_once_per_file_and_process():
    import subprocess
    import sys

    code = "import manip\nfor _ in range(3):\n    manip.Robot.load('panda')\n"
    err = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300).stderr
    assert err.count("MimicWarning") == 1, err
