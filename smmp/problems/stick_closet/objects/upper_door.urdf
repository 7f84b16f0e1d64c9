<?xml version="1.0"?>
<!-- The right-hand door of the wardrobe's top cabinet, problems/stick_closet (numbers: the
     folder's README.md). Frames: `hinge` is the hinge axis at the door's mid-height, on the
     back face of the panel at its outer (right) edge; with the door closed, x points into
     the cabinet and the panel extends along -y. The joint turns about -z, so positive
     values swing the free edge out into the room (the door opens). -->
<robot name="upper_door">
  <link name="hinge"/>

  <joint name="door_hinge" type="revolute">
    <parent link="hinge"/>
    <child link="panel"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.0" upper="1.75" velocity="1.0" effort="20"/>
  </joint>

  <link name="panel">
    <!-- 0.49 m wide, 0.46 m high, 20 mm thick: x in [-0.02, 0], y in [-0.495, -0.005],
         z in [-0.23, 0.23]; its outer face (seen from the room when closed) is x = -0.02 -->
    <collision name="panel">
      <origin xyz="-0.01 -0.25 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.49 0.46"/></geometry>
    </collision>
  </link>
</robot>
