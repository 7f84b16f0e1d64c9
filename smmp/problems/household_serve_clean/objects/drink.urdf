<?xml version="1.0"?>
<!-- The drink, problems/household_serve_clean: a 330 ml can, 66 mm across and 115 mm high
     (a cylinder of radius 0.033 m). The frame is at the can's centre, z along its axis. -->
<robot name="drink">
  <link name="can">
    <collision name="can">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.033" length="0.115"/></geometry>
    </collision>
  </link>
</robot>
