<?xml version="1.0"?>
<!-- The wardrobe's door for problems/tissue_box (numbers: the folder's README.md).
     Frames: `hinge` is the hinge axis on the floor, on the panel's back face at its right
     (east) edge; with the door shut, x points along the front from the free edge to the
     hinge and -y out of the wardrobe into the room. Positive angles swing the free edge
     out into the room (the door opens). -->
<robot name="closet_door">
  <link name="hinge"/>

  <joint name="door_hinge" type="revolute">
    <parent link="hinge"/>
    <child link="panel"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="1.8" velocity="1.0" effort="50"/>
  </joint>

  <link name="panel">
    <!-- 0.61 x 1.78 m, 20 mm thick: x in [-0.615, -0.005], y in [-0.02, 0], z in [0.11, 1.89] -->
    <collision name="panel">
      <origin xyz="-0.31 -0.01 1.0" rpy="0 0 0"/>
      <geometry><box size="0.61 0.02 1.78"/></geometry>
    </collision>
    <collision name="post_outer">   <!-- handle stand-offs, 11 mm short of the bar -->
      <origin xyz="-0.57 -0.0335 1.0" rpy="0 0 0"/>
      <geometry><box size="0.015 0.027 0.015"/></geometry>
    </collision>
    <collision name="post_inner">
      <origin xyz="-0.47 -0.0335 1.0" rpy="0 0 0"/>
      <geometry><box size="0.015 0.027 0.015"/></geometry>
    </collision>
  </link>

  <joint name="handle_mount" type="fixed">
    <parent link="panel"/>
    <child link="handle"/>
    <!-- bar centre 1.0 m high, 0.095 m from the free edge, 0.05 m out from the face -->
    <origin xyz="-0.52 -0.07 1.0" rpy="0 0 0"/>
  </joint>

  <link name="handle">
    <collision name="bar">   <!-- r = 12 mm, 0.14 m long, horizontal along the door -->
      <origin xyz="0 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.012" length="0.14"/></geometry>
    </collision>
  </link>
</robot>
