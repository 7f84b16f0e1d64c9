<?xml version="1.0"?>
<!-- Dresser with a top drawer for problems/bedroom_chair_door (numbers: the folder's
     README.md). Frames: `carcass` is the middle of the front edge on the floor; x points out
     of the front, z up. The carcass spans x in [-0.5, 0], y in [-0.45, 0.45], z in [0, 0.9];
     the drawer cavity x in [-0.48, 0], y in [-0.42, 0.42], z in [0.66, 0.86]. -->
<robot name="dresser">
  <link name="carcass">
    <collision name="lower">   <!-- the lower drawers, closed: one box -->
      <origin xyz="-0.25 0 0.33" rpy="0 0 0"/>
      <geometry><box size="0.5 0.9 0.66"/></geometry>
    </collision>
    <collision name="top">
      <origin xyz="-0.25 0 0.88" rpy="0 0 0"/>
      <geometry><box size="0.5 0.9 0.04"/></geometry>
    </collision>
    <collision name="side_left">
      <origin xyz="-0.25 0.435 0.76" rpy="0 0 0"/>
      <geometry><box size="0.5 0.03 0.2"/></geometry>
    </collision>
    <collision name="side_right">
      <origin xyz="-0.25 -0.435 0.76" rpy="0 0 0"/>
      <geometry><box size="0.5 0.03 0.2"/></geometry>
    </collision>
    <collision name="back">
      <origin xyz="-0.49 0 0.76" rpy="0 0 0"/>
      <geometry><box size="0.02 0.84 0.2"/></geometry>
    </collision>
  </link>

  <joint name="slide" type="prismatic">
    <parent link="carcass"/>
    <child link="drawer"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.005" upper="0.40" velocity="0.5" effort="50"/>
  </joint>

  <link name="drawer">
    <!-- 0.46 deep, 0.82 wide, 0.18 high; its front flush with the carcass; 1 cm gaps -->
    <collision name="body">
      <origin xyz="-0.23 0 0.76" rpy="0 0 0"/>
      <geometry><box size="0.46 0.82 0.18"/></geometry>
    </collision>
    <collision name="post_left">   <!-- handle stand-offs, 1 mm short of the bar -->
      <origin xyz="0.0225 0.07 0.80" rpy="0 0 0"/>
      <geometry><box size="0.043 0.015 0.015"/></geometry>
    </collision>
    <collision name="post_right">
      <origin xyz="0.0225 -0.07 0.80" rpy="0 0 0"/>
      <geometry><box size="0.043 0.015 0.015"/></geometry>
    </collision>
  </link>

  <joint name="handle_mount" type="fixed">
    <parent link="drawer"/>
    <child link="handle"/>
    <origin xyz="0.055 0 0.80" rpy="0 0 0"/>
  </joint>

  <link name="handle">
    <collision name="bar">   <!-- 0.18 m long along y, 20 mm square -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.18 0.02"/></geometry>
    </collision>
  </link>
</robot>
