<?xml version="1.0"?>
<!-- The bedroom door for problems/bedroom_chair_door (numbers: the folder's README.md).
     Frames: `frame` is the hinge line on the floor, on the hallway face of the wall at the
     doorway's north end; x points from the bedroom into the hallway (the door opens towards
     +x), the closed panel extends along -y. The bedroom side of the panel is its -x face. -->
<robot name="bedroom_door">
  <link name="frame"/>

  <joint name="hinge" type="revolute">
    <parent link="frame"/>
    <child link="panel"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="1.6" velocity="1.0" effort="100"/>
  </joint>

  <link name="panel">
    <!-- 0.98 x 2.0 m, 40 mm thick (x in [-0.045, -0.005]): 1 cm gaps to the wall ends and the
         floor; the hinge axis 5 mm beside its hallway face, so it clears the wall end -->
    <collision name="panel">
      <origin xyz="-0.025 -0.50 1.01" rpy="0 0 0"/>
      <geometry><box size="0.04 0.98 2.0"/></geometry>
    </collision>
    <!-- handle stand-offs on the bedroom face (x = -0.045), 5 mm short of the bar -->
    <collision name="post_outer">
      <origin xyz="-0.0635 -0.95 1.0" rpy="0 0 0"/>
      <geometry><box size="0.037 0.015 0.015"/></geometry>
    </collision>
    <collision name="post_inner">
      <origin xyz="-0.0635 -0.85 1.0" rpy="0 0 0"/>
      <geometry><box size="0.037 0.015 0.015"/></geometry>
    </collision>
  </link>

  <joint name="handle_mount" type="fixed">
    <parent link="panel"/>
    <child link="handle"/>
    <!-- bar centre 0.055 m in front of the bedroom face, 0.09 m from the free edge, 1.0 m high -->
    <origin xyz="-0.10 -0.90 1.0" rpy="0 0 0"/>
  </joint>

  <link name="handle">
    <collision name="bar">   <!-- r = 13 mm, 0.12 m long, horizontal along the panel -->
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.013" length="0.12"/></geometry>
    </collision>
  </link>
</robot>
