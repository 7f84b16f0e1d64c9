<?xml version="1.0"?>
<!-- The trash, problems/household_serve_clean: a crumpled ball of paper, 70 mm across (a
     sphere of radius 0.035 m). The frame is at its centre; the object's root is planar in
     scene.toml: pushed by the broom it slides on the floor, keeping its height. -->
<robot name="trash">
  <link name="paper">
    <collision name="ball">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>
</robot>
