<?xml version="1.0"?>
<!-- A rigid box for problems/rigid_pick_place, 5 x 5 x 12 cm (it fits the gripper's 85 mm stroke); the root frame is its centre. -->
<robot name="box">
  <link name="box">
    <collision name="body">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.12"/></geometry>
    </collision>
  </link>
</robot>
