<?xml version="1.0"?>
<!-- The fridge's door, problems/household_serve_clean (numbers: the folder's README.md).
     Frames: `hinge` is the hinge axis at floor level, 5 mm in front of the door's outer face
     at its hinge (east) edge, placed at world (0.05, 2.44, 0) with the world's axes. The
     closed panel extends along -x (west) and its outer face, with the handle, looks along
     -y (into the kitchen). The joint turns about +z: positive values swing the free edge
     out towards -y (the door opens). -->
<robot name="fridge_door">
  <link name="hinge"/>

  <joint name="fridge_hinge" type="revolute">
    <parent link="hinge"/>
    <child link="panel"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="1.62" velocity="1.0" effort="50"/>
  </joint>

  <link name="panel">
    <!-- 0.69 m wide, 1.79 m high, 50 mm thick: x in [-0.745, -0.055], y in [0.005, 0.055],
         z in [0.01, 1.80]; 5 mm in front of the fridge body's front (world y = 2.5) -->
    <collision name="panel">
      <origin xyz="-0.40 0.03 0.905" rpy="0 0 0"/>
      <geometry><box size="0.69 0.05 1.79"/></geometry>
    </collision>
    <!-- handle stand-offs from the outer face (y = 0.005), stopping 2 mm short of the bar -->
    <collision name="post_low">
      <origin xyz="-0.66 -0.0125 0.97" rpy="0 0 0"/>
      <geometry><box size="0.015 0.035 0.015"/></geometry>
    </collision>
    <collision name="post_high">
      <origin xyz="-0.66 -0.0125 1.23" rpy="0 0 0"/>
      <geometry><box size="0.015 0.035 0.015"/></geometry>
    </collision>
  </link>

  <joint name="handle_mount" type="fixed">
    <parent link="panel"/>
    <child link="handle"/>
    <!-- bar centre: 0.05 m in front of the outer face, 0.085 m from the free edge, 1.10 m high -->
    <origin xyz="-0.66 -0.045 1.10" rpy="0 0 0"/>
  </joint>

  <link name="handle">
    <!-- a vertical bar: cylinder r = 0.013, 0.30 m long (z in [0.95, 1.25] above the floor) -->
    <collision name="bar">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.013" length="0.30"/></geometry>
    </collision>
  </link>
</robot>
