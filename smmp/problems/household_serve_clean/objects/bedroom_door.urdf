<?xml version="1.0"?>
<!-- The bedroom door, problems/household_serve_clean (numbers: the folder's README.md).
     Frames: `hinge` is the hinge axis at floor level, 5 mm in front of the panel's
     living-room (+x) face at its hinge (north) edge, placed at world (-0.945, 1.895, 0) with
     the world's axes. The closed panel extends along -y and sits in the doorway of the wall
     x in [-1.05, -0.95]; its +x face, with the handle, looks into the living room. The joint
     turns about +z: positive values swing the free edge out towards +x (the door opens into
     the living room: it is pulled open). -->
<robot name="bedroom_door">
  <link name="hinge"/>

  <joint name="door_hinge" type="revolute">
    <parent link="hinge"/>
    <child link="panel"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="1.5707963" velocity="1.0" effort="100"/>
  </joint>

  <link name="panel">
    <!-- 1.08 m wide, 2.04 m high, 40 mm thick: x in [-0.045, -0.005], y in [-1.085, -0.005],
         z in [0.01, 2.05]; 1 cm gaps to the jambs, the floor and the lintel -->
    <collision name="panel">
      <origin xyz="-0.025 -0.545 1.03" rpy="0 0 0"/>
      <geometry><box size="0.04 1.08 2.04"/></geometry>
    </collision>
    <!-- handle stand-offs from the living-room face (x = -0.005), stopping 2 mm short of the bar -->
    <collision name="post_outer">
      <origin xyz="0.0125 -1.04 0.95" rpy="0 0 0"/>
      <geometry><box size="0.035 0.015 0.015"/></geometry>
    </collision>
    <collision name="post_inner">
      <origin xyz="0.0125 -0.96 0.95" rpy="0 0 0"/>
      <geometry><box size="0.035 0.015 0.015"/></geometry>
    </collision>
  </link>

  <joint name="handle_mount" type="fixed">
    <parent link="panel"/>
    <child link="handle"/>
    <!-- bar centre: 0.05 m in front of the living-room face, 0.085 m from the free edge, 0.95 m high -->
    <origin xyz="0.045 -1.00 0.95" rpy="0 0 0"/>
  </joint>

  <link name="handle">
    <!-- bar: cylinder r = 0.013, 0.10 m long, horizontal along the panel (y) -->
    <collision name="bar">
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.013" length="0.10"/></geometry>
    </collision>
  </link>
</robot>
