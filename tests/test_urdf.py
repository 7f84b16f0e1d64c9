"""URDF import: what is read, how it is normalised, and one-line errors for bad input."""

import math

import numpy as np
import pytest

from smmp.errors import SmmpError
from smmp.kinematics.tree import Box, Capsule, Cylinder, Mesh, Sphere
from smmp.kinematics.urdf import load_urdf, parse_urdf

DOOR = """<?xml version="1.0"?>
<robot name="door">
  <link name="frame"/>
  <link name="panel">
    <collision name="slab">
      <origin xyz="0 -0.55 1.03" rpy="0 0 0"/>
      <geometry><box size="0.04 1.1 2.06"/></geometry>
    </collision>
  </link>
  <link name="handle">
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.013" length="0.1"/></geometry></collision>
    <collision><geometry><sphere radius="0.02"/></geometry></collision>
    <collision><geometry><capsule radius="0.01" length="0.05"/></geometry></collision>
  </link>
  <link name="knob"/>
  <joint name="hinge" type="revolute">
    <parent link="frame"/><child link="panel"/>
    <origin xyz="5 0.55 0" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1.5707963" upper="1.5707963" velocity="1.0" effort="10"/>
  </joint>
  <joint name="latch" type="continuous">
    <parent link="panel"/><child link="handle"/>
    <origin xyz="-0.15 -1.0 0.95"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="knob_fix" type="fixed">
    <parent link="handle"/><child link="knob"/>
  </joint>
</robot>
"""


def write(tmp_path, text, name="obj.urdf"):
    p = tmp_path / name
    p.write_text(text)
    return p


def robot(body: str) -> str:
    return f'<robot name="t">{body}</robot>'


def test_door_is_read_with_geometry_joints_and_limits(tmp_path):
    tree = load_urdf(write(tmp_path, DOOR))
    assert tree.name == "door" and tree.root == "frame"
    assert list(tree.joints) == ["hinge", "latch", "knob_fix"]
    hinge = tree.joints["hinge"]
    assert hinge.type == "revolute" and (hinge.parent, hinge.child) == ("frame", "panel")
    np.testing.assert_allclose(hinge.axis, [0, 0, 1])  # normalised
    assert (hinge.lower, hinge.upper, hinge.velocity) == (-1.5707963, 1.5707963, 1.0)
    np.testing.assert_allclose(hinge.origin[:3, 3], [5, 0.55, 0])
    np.testing.assert_allclose(hinge.origin[:3, :3], [[-1, 0, 0], [0, -1, 0], [0, 0, 1]], atol=1e-12)
    slab = tree.links["panel"].geometries[0]
    assert slab.shape == Box((0.04, 1.1, 2.06)) and slab.name == "slab"
    np.testing.assert_allclose(slab.origin[:3, 3], [0, -0.55, 1.03])
    shapes = [g.shape for g in tree.links["handle"].geometries]
    assert shapes == [Cylinder(0.013, 0.1), Sphere(0.02), Capsule(0.01, 0.05)]
    assert tree.links["knob"].geometries == []


def test_continuous_becomes_revolute_with_pi_limits_and_fixed_keeps_no_axis_check(tmp_path):
    tree = load_urdf(write(tmp_path, DOOR))
    latch = tree.joints["latch"]
    assert latch.type == "revolute"
    assert (latch.lower, latch.upper, latch.velocity) == (-math.pi, math.pi, math.inf)
    assert tree.joints["knob_fix"].type == "fixed"


def test_default_axis_is_x_and_missing_velocity_is_unbounded():
    tree = parse_urdf(robot("""<link name="a"/><link name="b"/>
        <joint name="j" type="prismatic"><parent link="a"/><child link="b"/>
        <limit lower="0" upper="0.8"/></joint>"""), "mem", ".")
    j = tree.joints["j"]
    np.testing.assert_allclose(j.axis, [1, 0, 0])
    assert (j.lower, j.upper, j.velocity) == (0.0, 0.8, math.inf)


def test_joints_are_stored_parent_first_even_if_the_file_lists_children_first():
    tree = parse_urdf(robot("""<link name="a"/><link name="b"/><link name="c"/><link name="d"/>
        <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
        <joint name="ad" type="fixed"><parent link="a"/><child link="d"/></joint>
        <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>"""), "mem", ".")
    assert list(tree.joints) == ["ad", "ab", "bc"]


def test_mesh_is_resolved_relative_to_the_urdf_with_scale(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "m.stl").write_text("solid m\nendsolid m\n")
    sub = tmp_path / "urdf"
    sub.mkdir()
    text = robot('<link name="a"><collision><geometry>'
                 '<mesh filename="../meshes/m.stl" scale="2 2 3"/></geometry></collision></link>')
    tree = load_urdf(write(sub, text), root_dir=tmp_path)
    shape = tree.links["a"].geometries[0].shape
    assert shape == Mesh((tmp_path / "meshes" / "m.stl").resolve(), (2.0, 2.0, 3.0))


def test_package_uri_is_looked_up_below_the_problem_folder(tmp_path):
    (tmp_path / "pkg" / "meshes").mkdir(parents=True)
    (tmp_path / "pkg" / "meshes" / "m.stl").write_text("solid m\nendsolid m\n")
    text = robot('<link name="a"><collision><geometry>'
                 '<mesh filename="package://pkg/meshes/m.stl"/></geometry></collision></link>')
    tree = load_urdf(write(tmp_path, text))
    assert tree.links["a"].geometries[0].shape.path == (tmp_path / "pkg" / "meshes" / "m.stl").resolve()


LINKS_AB = '<link name="a"/><link name="b"/>'


def rev(body="", name="j", parent="a", child="b", jtype="revolute", limit='<limit lower="-1" upper="1"/>'):
    return (f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
            f"{body}{limit}</joint>")


MALFORMED = {
    "xml_syntax": ("<robot><link name='a'></robot>", "XML syntax error at line 1"),
    "not_robot": ("<model/>", "expected <robot>"),
    "unknown_joint_type": (robot(LINKS_AB + rev(jtype="floating")), "type='floating': unknown joint type"),
    "missing_parent_link": (robot(LINKS_AB + rev(parent="zz")), "<parent link='zz'>: no such link"),
    "missing_child_element": (robot(LINKS_AB + '<joint name="j" type="fixed"><parent link="a"/></joint>'),
                              "missing <child link=...>"),
    "two_parents": (robot('<link name="a"/><link name="b"/><link name="c"/>' + rev(name="j1", child="c")
                          + rev(name="j2", parent="b", child="c") + rev(name="j3", child="b")),
                    "link 'c' already has parent joint 'j1'"),
    "no_root": (robot(LINKS_AB + rev(name="j1") + rev(name="j2", parent="b", child="a")), "no root link"),
    "detached_loop": (robot('<link name="r"/>' + LINKS_AB + rev(name="j1") + rev(name="j2", parent="b", child="a")),
                      "part of a loop not connected to root 'r'"),
    "several_roots": (robot('<link name="a"/><link name="b"/><link name="c"/>' + rev()), "several root links"),
    "non_numeric_origin": (robot(LINKS_AB + rev('<origin xyz="0 x 0"/>')), "<origin> xyz='0 x 0': not a number"),
    "short_origin": (robot(LINKS_AB + rev('<origin xyz="0 0"/>')), "expected 3 finite number(s)"),
    "non_numeric_limit": (robot(LINKS_AB + rev(limit='<limit lower="a" upper="1"/>')), "lower='a': not a number"),
    "zero_axis": (robot(LINKS_AB + rev('<axis xyz="0 0 0"/>')), "zero axis"),
    "lower_above_upper": (robot(LINKS_AB + rev(limit='<limit lower="2" upper="1"/>')), "lower > upper"),
    "revolute_without_limit": (robot(LINKS_AB + rev(limit="")), "needs a <limit"),
    "duplicate_link": (robot('<link name="a"/><link name="a"/>'), "link 'a': defined twice"),
    "unknown_geometry": (robot('<link name="a"><collision><geometry><cone/></geometry></collision></link>'),
                         "unknown geometry"),
    "negative_radius": (robot('<link name="a"><collision><geometry><sphere radius="-1"/></geometry>'
                              '</collision></link>'), "radius='-1': must be positive"),
    "missing_mesh": (robot('<link name="a"><collision><geometry><mesh filename="nope.stl"/></geometry>'
                           '</collision></link>'), "filename='nope.stl': mesh file not found"),
    "mesh_escapes": (robot('<link name="a"><collision><geometry><mesh filename="../secret.stl"/>'
                           '</geometry></collision></link>'), "resolves outside the problem folder"),
    "absolute_mesh_escapes": (robot('<link name="a"><collision><geometry><mesh filename="file:///etc/passwd"/>'
                                    '</geometry></collision></link>'), "resolves outside the problem folder"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_urdf_gives_one_line_naming_file_and_element(tmp_path, case):
    text, expected = MALFORMED[case]
    folder = tmp_path / "problem"
    folder.mkdir()
    (tmp_path / "secret.stl").write_text("solid s\nendsolid s\n")  # exists, but outside the folder
    path = write(folder, text)
    with pytest.raises(SmmpError) as err:
        load_urdf(path)
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(str(path)) and expected in msg, msg


def test_missing_file_is_reported(tmp_path):
    with pytest.raises(SmmpError, match="obj.urdf: URDF file not found"):
        load_urdf(tmp_path / "obj.urdf")


def test_errors_carry_the_line_of_the_element(tmp_path):
    text = "<robot name='t'>\n<link name='a'/>\n<link name='b'/>\n<joint name='j' type='weird'>\n</joint>\n</robot>"
    with pytest.raises(SmmpError, match=r"\(line 4\)"):
        load_urdf(write(tmp_path, text))


def test_symlink_out_of_the_folder_is_rejected(tmp_path):
    folder = tmp_path / "problem"
    folder.mkdir()
    (tmp_path / "outside.stl").write_text("solid s\nendsolid s\n")
    (folder / "link.stl").symlink_to(tmp_path / "outside.stl")
    text = robot('<link name="a"><collision><geometry><mesh filename="link.stl"/></geometry></collision></link>')
    with pytest.raises(SmmpError, match="outside the problem folder"):
        load_urdf(write(folder, text))
