<?xml version="1.0"?>
<!-- Desk chair on castors for problems/bedroom_chair_door (numbers: the folder's README.md).
     Rigid, with a planar root: it rolls on the floor, keeping its height, roll and pitch.
     Frames: `base` is the centre of the castor star on the floor; x points from the
     backrest to the front of the seat, z up. A handle bar stands on the backrest's top. -->
<robot name="chair">
  <link name="base">
    <collision name="castors">   <!-- the five-arm star with its castors, as a disc -->
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.30" length="0.08"/></geometry>
    </collision>
    <collision name="column">
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.34"/></geometry>
    </collision>
    <collision name="seat">
      <origin xyz="0 0 0.455" rpy="0 0 0"/>
      <geometry><box size="0.46 0.46 0.07"/></geometry>
    </collision>
    <collision name="back_support">
      <origin xyz="-0.215 0 0.52" rpy="0 0 0"/>
      <geometry><box size="0.03 0.06 0.06"/></geometry>
    </collision>
    <collision name="backrest">
      <origin xyz="-0.23 0 0.75" rpy="0 0 0"/>
      <geometry><box size="0.04 0.44 0.40"/></geometry>
    </collision>
    <collision name="post_left">  <!-- from the backrest's top (0.95) to 2 mm under the bar -->
      <origin xyz="-0.23 0.08 0.97" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.04"/></geometry>
    </collision>
    <collision name="post_right">
      <origin xyz="-0.23 -0.08 0.97" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.04"/></geometry>
    </collision>
  </link>

  <joint name="handle_mount" type="fixed">
    <parent link="base"/>
    <child link="handle"/>
    <origin xyz="-0.23 0 1.002" rpy="0 0 0"/>
  </joint>

  <link name="handle">
    <!-- bar r = 12 mm, 0.22 m long, along y, 5 cm above the backrest -->
    <collision name="bar">
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.012" length="0.22"/></geometry>
    </collision>
  </link>
</robot>
