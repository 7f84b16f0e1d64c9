<?xml version="1.0"?>
<!-- A small box (30 x 30 x 60 mm, rigid) for problems/aerial_drawer; the frame is its centre. -->
<robot name="box">
  <link name="box">
    <collision name="body">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.06"/></geometry>
    </collision>
  </link>
</robot>
