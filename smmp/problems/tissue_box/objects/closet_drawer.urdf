<?xml version="1.0"?>
<!-- The drawer inside the wardrobe for problems/tissue_box (numbers: the folder's README.md).
     Frames: `runners` is the middle of the drawer slot's front edge at the height of the
     board the drawer runs on (z = 0.45 m), 7 cm behind the wardrobe's front; x points out of
     the wardrobe (the drawer slides along +x), z up. The runners are geometry-less: the
     board is part of the wardrobe. The drawer is an open tray. -->
<robot name="closet_drawer">
  <link name="runners"/>

  <joint name="drawer_slide" type="prismatic">
    <parent link="runners"/>
    <child link="tray"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.005" upper="0.30" velocity="0.3" effort="30"/>
  </joint>

  <link name="tray">
    <!-- 0.48 deep, 0.54 wide; front panel 20 mm x 0.17 m; floor 10 mm (top at z = 0.015);
         walls 10 mm, 0.12 m high; 5 mm above the board, 2 cm from the wardrobe's sides -->
    <collision name="front">
      <origin xyz="-0.01 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.02 0.54 0.17"/></geometry>
    </collision>
    <collision name="floor">
      <origin xyz="-0.245 0 0.01" rpy="0 0 0"/>
      <geometry><box size="0.45 0.52 0.01"/></geometry>
    </collision>
    <collision name="wall_left">
      <origin xyz="-0.245 0.265 0.065" rpy="0 0 0"/>
      <geometry><box size="0.45 0.01 0.12"/></geometry>
    </collision>
    <collision name="wall_right">
      <origin xyz="-0.245 -0.265 0.065" rpy="0 0 0"/>
      <geometry><box size="0.45 0.01 0.12"/></geometry>
    </collision>
    <collision name="wall_back">
      <origin xyz="-0.475 0 0.065" rpy="0 0 0"/>
      <geometry><box size="0.01 0.52 0.12"/></geometry>
    </collision>
    <collision name="post_left">   <!-- handle stand-offs, 2 mm short of the bar -->
      <origin xyz="0.0115 0.05 0.13" rpy="0 0 0"/>
      <geometry><box size="0.023 0.012 0.012"/></geometry>
    </collision>
    <collision name="post_right">
      <origin xyz="0.0115 -0.05 0.13" rpy="0 0 0"/>
      <geometry><box size="0.023 0.012 0.012"/></geometry>
    </collision>
  </link>

  <joint name="handle_mount" type="fixed">
    <parent link="tray"/>
    <child link="handle"/>
    <origin xyz="0.035 0 0.13" rpy="0 0 0"/>
  </joint>

  <link name="handle">
    <collision name="bar">   <!-- 0.14 m long along y, 20 mm square -->
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.14 0.02"/></geometry>
    </collision>
  </link>
</robot>
