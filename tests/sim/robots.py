"""Point-mass robots for the contact tests: prismatic joints carrying one body of mass ``mass``."""

from manip import Robot

_LINK = """  <link name="{name}">
    <inertial><mass value="{mass}"/><inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
"""
_JOINT = """  <joint name="{name}" type="prismatic">
    <parent link="{parent}"/><child link="{child}"/><axis xyz="{axis}"/>
    <limit lower="-10" upper="10" effort="1000" velocity="100"/>
  </joint>
"""


def point_mass(axes: str = "z", mass: float = 2.0) -> Robot:
    """A point mass of ``mass`` kg moved by prismatic joints along the world ``axes`` (e.g. "xz"), in
    order; its frame ``tool`` at the mass. Gravity -9.81 z."""
    unit = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1"}
    parts = ['<robot name="point_mass">\n  <link name="base"/>\n']
    parent = "base"
    for k, a in enumerate(axes):
        child = "body" if k == len(axes) - 1 else f"carriage{k}"
        m, i = (mass, 1e-4) if child == "body" else (1e-9, 1e-12)
        parts.append(_LINK.format(name=child, mass=m, i=i))
        parts.append(_JOINT.format(name=f"slide_{a}", parent=parent, child=child, axis=unit[a]))
        parent = child
    parts.append(
        '  <link name="tool"/>\n  <joint name="tool_joint" type="fixed"><parent link="body"/><child link="tool"/></joint>\n'
    )
    parts.append("</robot>\n")
    return Robot.from_urdf("".join(parts), ee="tool")
