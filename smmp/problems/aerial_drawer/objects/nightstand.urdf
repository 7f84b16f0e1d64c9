<?xml version="1.0"?>
<!-- Nightstand with one drawer for problems/aerial_drawer (numbers: the folder's README.md).
     Frames: `carcass` is the middle of the front edge at floor level; x points out of the
     front (into the room), z up. The carcass spans x in [-0.40, 0], y in [-0.25, 0.25],
     z in [0, 0.60]; the drawer cavity is x in [-0.38, 0], y in [-0.23, 0.23],
     z in [0.40, 0.58]. The drawer is an open tray sliding along +x. -->
<robot name="nightstand">
  <link name="carcass">
    <collision name="cupboard">  <!-- the closed lower part -->
      <origin xyz="-0.20 0 0.20" rpy="0 0 0"/>
      <geometry><box size="0.40 0.50 0.40"/></geometry>
    </collision>
    <collision name="top">
      <origin xyz="-0.20 0 0.59" rpy="0 0 0"/>
      <geometry><box size="0.40 0.50 0.02"/></geometry>
    </collision>
    <collision name="side_left">
      <origin xyz="-0.20 0.24 0.49" rpy="0 0 0"/>
      <geometry><box size="0.40 0.02 0.18"/></geometry>
    </collision>
    <collision name="side_right">
      <origin xyz="-0.20 -0.24 0.49" rpy="0 0 0"/>
      <geometry><box size="0.40 0.02 0.18"/></geometry>
    </collision>
    <collision name="back">
      <origin xyz="-0.39 0 0.49" rpy="0 0 0"/>
      <geometry><box size="0.02 0.46 0.18"/></geometry>
    </collision>
  </link>

  <joint name="drawer_slide" type="prismatic">
    <parent link="carcass"/>
    <child link="drawer"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.005" upper="0.30" velocity="0.3" effort="20"/>
  </joint>

  <link name="drawer">
    <!-- closed: front panel flush with the carcass, 5 mm gaps at the sides and the top;
         tray 0.35 m deep, 0.45 m wide, walls 10 mm, 12 cm high; its floor top at z = 0.42 -->
    <collision name="front">
      <origin xyz="-0.01 0 0.49" rpy="0 0 0"/>
      <geometry><box size="0.02 0.45 0.17"/></geometry>
    </collision>
    <collision name="floor">
      <origin xyz="-0.195 0 0.415" rpy="0 0 0"/>
      <geometry><box size="0.35 0.43 0.01"/></geometry>
    </collision>
    <collision name="wall_left">
      <origin xyz="-0.195 0.22 0.47" rpy="0 0 0"/>
      <geometry><box size="0.35 0.01 0.12"/></geometry>
    </collision>
    <collision name="wall_right">
      <origin xyz="-0.195 -0.22 0.47" rpy="0 0 0"/>
      <geometry><box size="0.35 0.01 0.12"/></geometry>
    </collision>
    <collision name="wall_back">
      <origin xyz="-0.365 0 0.47" rpy="0 0 0"/>
      <geometry><box size="0.01 0.43 0.12"/></geometry>
    </collision>
    <!-- handle posts from the front face (x = 0) to 6 mm short of the bar -->
    <collision name="post_left">
      <origin xyz="0.026 0.05 0.53" rpy="0 0 0"/>
      <geometry><box size="0.052 0.012 0.012"/></geometry>
    </collision>
    <collision name="post_right">
      <origin xyz="0.026 -0.05 0.53" rpy="0 0 0"/>
      <geometry><box size="0.052 0.012 0.012"/></geometry>
    </collision>
  </link>

  <joint name="handle_mount" type="fixed">
    <parent link="drawer"/>
    <child link="handle"/>
    <origin xyz="0.066 0 0.53" rpy="0 0 0"/>
  </joint>

  <link name="handle">
    <!-- bar 0.12 m long along y, 16 mm square, its centre 66 mm in front of the drawer front -->
    <collision name="bar">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.016 0.12 0.016"/></geometry>
    </collision>
  </link>
</robot>
