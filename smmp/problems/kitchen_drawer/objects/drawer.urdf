<?xml version="1.0"?>
<!-- Drawer chest for problems/kitchen_drawer (numbers: docs/problem-format.md, "kitchen_drawer").
     Frames: `housing` is the centre of the closed drawer body (placed at world (4, 2.5, 0.9),
     yaw pi); the drawer slides along +x (out of the front, which faces world -x). -->
<robot name="drawer">
  <link name="housing">
    <!-- 0.02 m walls with 0.01 m gaps around the 1.0 x 0.6 x 0.3 m drawer; open front at x = 0.5 -->
    <collision name="top">
      <origin xyz="-0.015 0 0.17" rpy="0 0 0"/>
      <geometry><box size="1.03 0.68 0.02"/></geometry>
    </collision>
    <collision name="bottom">
      <origin xyz="-0.015 0 -0.17" rpy="0 0 0"/>
      <geometry><box size="1.03 0.68 0.02"/></geometry>
    </collision>
    <collision name="left">
      <origin xyz="-0.015 0.32 0" rpy="0 0 0"/>
      <geometry><box size="1.03 0.02 0.32"/></geometry>
    </collision>
    <collision name="right">
      <origin xyz="-0.015 -0.32 0" rpy="0 0 0"/>
      <geometry><box size="1.03 0.02 0.32"/></geometry>
    </collision>
    <collision name="back">
      <origin xyz="-0.52 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.62 0.32"/></geometry>
    </collision>
  </link>

  <joint name="slide" type="prismatic">
    <parent link="housing"/>
    <child link="drawer"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.01" upper="0.8" velocity="0.5" effort="100"/>
  </joint>

  <link name="drawer">
    <collision name="body">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="1.0 0.6 0.3"/></geometry>
    </collision>
    <!-- handle stand-offs from the front face (x = 0.5), stopping 2 mm short of the bar -->
    <collision name="post_left">
      <origin xyz="0.524 0.085 0" rpy="0 0 0"/>
      <geometry><box size="0.048 0.015 0.015"/></geometry>
    </collision>
    <collision name="post_right">
      <origin xyz="0.524 -0.085 0" rpy="0 0 0"/>
      <geometry><box size="0.048 0.015 0.015"/></geometry>
    </collision>
  </link>

  <joint name="handle_mount" type="fixed">
    <parent link="drawer"/>
    <child link="handle"/>
    <origin xyz="0.56 0 0" rpy="0 0 0"/>
  </joint>

  <link name="handle">
    <!-- bar 0.19 m long (a quarter of the drawer width + 2 x 0.02, as the reference), 0.02 x 0.02 -->
    <collision name="bar">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.19 0.02"/></geometry>
    </collision>
  </link>
</robot>
