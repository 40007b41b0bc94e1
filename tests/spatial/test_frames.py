"""manip.frames.FrameGraph: transform equations, loops, unknown frames."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from manip import errors
from manip import spatial as sp
from manip.spatial.frames import FrameGraph


def pose(a, p):
    return sp.transform(sp.euler_to_rot("ZYX", a), p)


angles = st.tuples(*[st.floats(-3, 3)] * 3)
vec = st.tuples(*[st.floats(-2, 2)] * 3)


@given(a1=angles, p1=vec, a2=angles, p2=vec, a3=angles, p3=vec)
def test_transform_equation_of_fig_2_14(a1, p1, a2, p2, a3, p3):
    """U T_D = U T_A A T_D = U T_B B T_C C T_D; solve B T_C from the loop."""
    T_U_A, T_A_D, T_U_B = pose(a1, p1), pose(a2, p2), pose(a3, p3)
    g = FrameGraph()
    g.add("U", "A", T_U_A)
    g.add("A", "D", T_A_D)
    g.add("U", "B", T_U_B)
    T_C_D = pose((0.1, 0.2, 0.3), (0.5, 0, 0))
    g.add("C", "D", T_C_D)
    expected = np.linalg.inv(T_U_B) @ T_U_A @ T_A_D @ np.linalg.inv(T_C_D)
    np.testing.assert_allclose(g.transform("B", "C"), expected, atol=1e-9)
    # the loop closes consistently when the solved transform is added
    g.add("B", "C", expected)
    np.testing.assert_allclose(g.transform("B", "C"), expected, atol=1e-9)


def test_inconsistent_loop_is_rejected_and_named():
    g = FrameGraph()
    g.add("U", "A", pose((0, 0, 0), (1, 0, 0)))
    g.add("A", "B", pose((0.5, 0, 0), (0, 1, 0)))
    with pytest.raises(errors.FrameLoopError) as info:
        g.add("U", "B", pose((0.5, 0, 0), (1, 1.001, 0)))
    assert set(info.value.loop) == {"U", "A", "B"}
    assert "U -> A -> B -> U" in str(info.value)
    # nothing was added
    g.add("U", "B", pose((0.5, 0, 0), (1, 1, 0)))


def test_unknown_frame_lists_the_known_ones():
    g = FrameGraph()
    g.add("base", "tool", np.eye(4))
    with pytest.raises(errors.FrameNotFound) as info:
        g.transform("base", "bolt")
    assert info.value.available == ["base", "tool"]
    assert "base, tool" in str(info.value)


def test_disconnected_frames():
    g = FrameGraph()
    g.add("a", "b", np.eye(4))
    g.add("c", "d", np.eye(4))
    with pytest.raises(errors.FramesNotConnected):
        g.transform("a", "d")
    np.testing.assert_array_equal(g.transform("a", "a"), np.eye(4))


@pytest.mark.parametrize(
    "parent, child, T",
    [("a", "a", np.eye(4)), ("", "b", np.eye(4)), ("a", 3, np.eye(4)), ("a", "b", np.eye(3))],
)
def test_bad_edges(parent, child, T):
    with pytest.raises(errors.ShapeError):
        FrameGraph().add(parent, child, T)
