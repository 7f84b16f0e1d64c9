<?xml version="1.0"?>
<!-- The broom (a tool), problems/household_serve_clean (numbers: the folder's README.md).
     A 25 mm stick (capsules of radius 0.0125 m) 1.35 m long and an angle broom's head, set
     at 0.70 rad (40 degrees) to the stick, so that its bristles lie flat on the floor when
     the stick is held 40 degrees above the floor. Frames: x along the stick, from the grip
     towards the head.
       grip   the URDF root, 0.10 m from the stick's back end; the gripper holds the broom here
       stick  the middle, 0.25 m to 1.25 m past the grip (it lies on the bench)
       head   frame at the top of the head, where the stick ends (1.25 m past the grip),
              turned -0.70 rad about the stick's y axis: with the stick 40 degrees above the
              floor, the head frame's z points up. The tool's tip: the trash is attached to it
              (against the head's -x face, the face towards the grip) while the broom pulls it. -->
<robot name="broom">
  <link name="grip">
    <!-- x in [-0.10, 0.25] including the caps -->
    <collision name="grip">
      <origin xyz="0.075 0 0" rpy="0 1.5707963 0"/>
      <geometry><capsule radius="0.0125" length="0.325"/></geometry>
    </collision>
  </link>

  <joint name="grip_to_stick" type="fixed">
    <parent link="grip"/>
    <child link="stick"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
  </joint>

  <link name="stick">
    <!-- stick x in [0, 0.97] (grip x in [0.25, 1.22]) including the caps, ending 3 cm short
         of the head's top -->
    <collision name="stick">
      <origin xyz="0.485 0 0" rpy="0 1.5707963 0"/>
      <geometry><capsule radius="0.0125" length="0.945"/></geometry>
    </collision>
  </link>

  <joint name="stick_to_head" type="fixed">
    <parent link="stick"/>
    <child link="head"/>
    <origin xyz="1.0 0 0" rpy="0 -0.70 0"/>
  </joint>

  <link name="head">
    <!-- the bristle block: 0.05 m thick (x), 0.28 m wide (y), 0.10 m high (z in [-0.10, 0]) -->
    <collision name="bristles">
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.05 0.28 0.10"/></geometry>
    </collision>
  </link>
</robot>
