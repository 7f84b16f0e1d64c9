<?xml version="1.0"?>
<!-- A slim tissue box (rigid), 0.20 x 0.075 x 0.10 m, for problems/tissue_box; the frame is
     its centre, x along its length. The gripper closes across its 75 mm width. -->
<robot name="tissue_box">
  <link name="box">
    <collision name="body">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.20 0.075 0.10"/></geometry>
    </collision>
  </link>
</robot>
