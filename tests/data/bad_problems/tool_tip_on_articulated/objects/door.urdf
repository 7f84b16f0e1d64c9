<?xml version="1.0"?>
<robot name="door">
  <link name="base"/>
  <joint name="hinge" type="revolute">
    <parent link="base"/>
    <child link="panel"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57" upper="1.57" velocity="1.0"/>
  </joint>
  <link name="panel">
    <collision>
      <origin xyz="-0.02 -0.5 1.0"/>
      <geometry><box size="0.04 1.0 2.0"/></geometry>
    </collision>
  </link>
  <joint name="handle_mount" type="fixed">
    <parent link="panel"/>
    <child link="handle"/>
    <origin xyz="-0.1 -0.9 0.95"/>
  </joint>
  <link name="handle">
    <collision><geometry><cylinder radius="0.013" length="0.1"/></geometry></collision>
  </link>
</robot>
