<?xml version="1.0"?>
<!-- Door for problems/door_corridor (numbers: docs/problem-format.md, "door_corridor").
     Frames: `base` is the hinge line at floor level (placed at world (5, 0.55, 0));
     x points out of the corridor (the door opens towards +x), the closed panel extends
     along -y. The corridor side of the panel is its -x face. -->
<robot name="door">
  <link name="base"/>

  <joint name="hinge" type="revolute">
    <parent link="base"/>
    <child link="panel"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963" upper="1.5707963" velocity="1.0" effort="100"/>
  </joint>

  <link name="panel">
    <!-- 1.08 x 2.04 m, 0.04 m thick (x in [-0.045, -0.005]); 1 cm gap to the wall at either
         side, floor and top; the hinge axis runs 5 mm beside the panel's room-side (+x) face at
         its hinge edge, like a hinge pin, so the panel clears the wall end for every opening
         angle up to pi/2 -->
    <collision name="panel">
      <origin xyz="-0.025 -0.55 1.03" rpy="0 0 0"/>
      <geometry><box size="0.04 1.08 2.04"/></geometry>
    </collision>
    <!-- handle stand-offs from the corridor face (x = -0.045), stopping 2 mm short of the bar -->
    <collision name="post_outer">
      <origin xyz="-0.065 -1.04 0.95" rpy="0 0 0"/>
      <geometry><box size="0.04 0.015 0.015"/></geometry>
    </collision>
    <collision name="post_inner">
      <origin xyz="-0.065 -0.96 0.95" rpy="0 0 0"/>
      <geometry><box size="0.04 0.015 0.015"/></geometry>
    </collision>
  </link>

  <joint name="handle_mount" type="fixed">
    <parent link="panel"/>
    <child link="handle"/>
    <!-- bar centre: 0.055 m in front of the corridor face, 0.09 m from the free edge, 0.95 m high -->
    <origin xyz="-0.10 -1.00 0.95" rpy="0 0 0"/>
  </joint>

  <link name="handle">
    <!-- bar: cylinder r = 0.013, 0.10 m long, horizontal along the panel (y) -->
    <collision name="bar">
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.013" length="0.10"/></geometry>
    </collision>
  </link>
</robot>
