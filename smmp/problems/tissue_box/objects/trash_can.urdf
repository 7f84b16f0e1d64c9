<?xml version="1.0"?>
<!-- A trash can with a hinged lid for problems/tissue_box (numbers: the folder's README.md).
     Frames: `bin` is the middle of the can's base on the floor; x points out of its front,
     z up. Body 0.36 x 0.36 x 0.42 m, walls 10 mm. The lid hinges on the back top edge; the
     joint turns about -y, so positive angles lift the front edge (the lid opens). -->
<robot name="trash_can">
  <link name="bin">
    <collision name="bottom">
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.36 0.36 0.02"/></geometry>
    </collision>
    <collision name="front">
      <origin xyz="0.175 0 0.21" rpy="0 0 0"/>
      <geometry><box size="0.01 0.36 0.42"/></geometry>
    </collision>
    <collision name="back">
      <origin xyz="-0.175 0 0.21" rpy="0 0 0"/>
      <geometry><box size="0.01 0.36 0.42"/></geometry>
    </collision>
    <collision name="left">
      <origin xyz="0 0.175 0.21" rpy="0 0 0"/>
      <geometry><box size="0.34 0.01 0.42"/></geometry>
    </collision>
    <collision name="right">
      <origin xyz="0 -0.175 0.21" rpy="0 0 0"/>
      <geometry><box size="0.34 0.01 0.42"/></geometry>
    </collision>
  </link>

  <joint name="lid_hinge" type="revolute">
    <parent link="bin"/>
    <child link="lid"/>
    <!-- on the back top edge, 5 mm above the rim -->
    <origin xyz="-0.18 0 0.425" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="1.6" velocity="1.0" effort="10"/>
  </joint>

  <link name="lid">
    <!-- 0.37 x 0.37 m, 15 mm thick, from the hinge to 1 cm past the front -->
    <collision name="plate">
      <origin xyz="0.185 0 0.0075" rpy="0 0 0"/>
      <geometry><box size="0.37 0.37 0.015"/></geometry>
    </collision>
    <collision name="post_left">   <!-- lip stand-offs from the lid's front edge -->
      <origin xyz="0.378 0.05 0.0075" rpy="0 0 0"/>
      <geometry><box size="0.016 0.012 0.012"/></geometry>
    </collision>
    <collision name="post_right">
      <origin xyz="0.378 -0.05 0.0075" rpy="0 0 0"/>
      <geometry><box size="0.016 0.012 0.012"/></geometry>
    </collision>
  </link>

  <joint name="lip_mount" type="fixed">
    <parent link="lid"/>
    <child link="lip"/>
    <origin xyz="0.40 0 0.0075" rpy="0 0 0"/>
  </joint>

  <link name="lip">
    <collision name="bar">   <!-- 0.12 m long along y, 16 mm square, 3 cm in front of the lid -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.016 0.12 0.016"/></geometry>
    </collision>
  </link>
</robot>
