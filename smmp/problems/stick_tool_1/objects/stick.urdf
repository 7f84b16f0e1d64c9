<?xml version="1.0"?>
<!-- Rigid stick (a tool) for problems/stick_tool_1..3 (numbers: the folder's README.md).
     0.90 m long, 30 mm thick (capsules of radius 0.015 m). Frames: every link frame has x
     along the stick, pointing from the handle end to the tip.
       handle  the grip point (the URDF root), 0.05 m from the back end; the grasp is defined here
       shaft   the middle part, from 0.20 m to 0.75 m past the grip point (it rests on the stand)
       tip     frame AT the far end of the stick, 0.85 m past the grip point (the goal point)
     The stick is split into three links so that only the part lying on the stand is exempt
     from the stand while it is lifted (smmp.actions._exempt_resting_contacts). -->
<robot name="stick">
  <link name="handle">
    <!-- x in [-0.05, 0.20] including the caps -->
    <collision name="grip">
      <origin xyz="0.075 0 0" rpy="0 1.5707963 0"/>
      <geometry><capsule radius="0.015" length="0.22"/></geometry>
    </collision>
  </link>

  <joint name="handle_to_shaft" type="fixed">
    <parent link="handle"/>
    <child link="shaft"/>
    <origin xyz="0.20 0 0" rpy="0 0 0"/>
  </joint>

  <link name="shaft">
    <!-- shaft x in [0, 0.55] (handle x in [0.20, 0.75]) including the caps -->
    <collision name="shaft">
      <origin xyz="0.275 0 0" rpy="0 1.5707963 0"/>
      <geometry><capsule radius="0.015" length="0.52"/></geometry>
    </collision>
  </link>

  <joint name="shaft_to_tip" type="fixed">
    <parent link="shaft"/>
    <child link="tip"/>
    <origin xyz="0.65 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tip">
    <!-- the last 0.10 m: tip x in [-0.10, 0] including the caps; the frame is the very end -->
    <collision name="tip">
      <origin xyz="-0.05 0 0" rpy="0 1.5707963 0"/>
      <geometry><capsule radius="0.015" length="0.07"/></geometry>
    </collision>
  </link>
</robot>
