<?xml version="1.0"?>
<!-- Reaching pole (a tool) for problems/stick_closet (numbers: the folder's README.md).
     1.20 m long, 24 mm thick (capsules of radius 0.012 m) with a rubber cap (a sphere of
     radius 0.02 m) at the far end. Every link frame has x along the pole, from the grip
     towards the cap.
       grip  the URDF root, 0.10 m from the back end; the gripper holds the pole here
       pole  the middle, 0.25 m to 1.00 m past the grip (it lies on the side table)
       cap   frame AT the front of the rubber cap, 1.10 m past the grip: the tool's tip,
             the point that pushes the closet door -->
<robot name="pole">
  <link name="grip">
    <!-- x in [-0.10, 0.25] including the caps -->
    <collision name="grip">
      <origin xyz="0.075 0 0" rpy="0 1.5707963 0"/>
      <geometry><capsule radius="0.012" length="0.326"/></geometry>
    </collision>
  </link>

  <joint name="grip_to_pole" type="fixed">
    <parent link="grip"/>
    <child link="pole"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
  </joint>

  <link name="pole">
    <!-- pole x in [0, 0.75] (grip x in [0.25, 1.00]) including the caps -->
    <collision name="pole">
      <origin xyz="0.375 0 0" rpy="0 1.5707963 0"/>
      <geometry><capsule radius="0.012" length="0.726"/></geometry>
    </collision>
  </link>

  <joint name="pole_to_cap" type="fixed">
    <parent link="pole"/>
    <child link="cap"/>
    <origin xyz="0.85 0 0" rpy="0 0 0"/>
  </joint>

  <link name="cap">
    <!-- the last 0.10 m (cap x in [-0.10, 0]): the end of the pole and the rubber cap,
         whose front is the frame origin -->
    <collision name="end">
      <origin xyz="-0.06 0 0" rpy="0 1.5707963 0"/>
      <geometry><capsule radius="0.012" length="0.056"/></geometry>
    </collision>
    <collision name="rubber">
      <origin xyz="-0.02 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
</robot>
