<?xml version="1.0"?>
<!--
  KUKA LWR 4 with a simple parallel gripper: robosched's default robot.

  Written for robosched from the robot's published dimensions (KUKA LWR 4 data sheet; the same
  numbers appear in the public bullet3 kuka_lwr description): base to shoulder 0.31 m
  (0.11 + 0.20), upper arm 0.40 m (0.20 + 0.20), forearm 0.39 m (0.20 + 0.19), wrist to flange
  0.078 m. Joint axes z, y, z, y, z, y, z; limits +-170, +-120, +-170, +-120, +-170, +-120,
  +-170 degrees; velocity limits 1.92, 1.92, 2.23, 2.23, 3.56, 3.21, 3.21 rad/s.
  Collision geometry is primitive shapes sized like the real links (radius 0.06-0.07 m); no
  meshes. Units: metres, radians, rad/s. Frames: every link frame sits on its joint axis, z up
  at q = 0; the root is the robot base (lwr_link_0), whose bottom is 5 mm above z = 0 so that a
  table top at z = 0 does not touch it.

  Tool: tool_link is the gripper (palm and two open fingers, boxes) fixed to the flange; the
  TCP frame `tcp` is 0.12 m beyond the flange, z along the approach direction, x and y turned
  180 degrees from the flange's. With the TCP pointing down, the orientation (w, x, y, z) is
  (0, 1, 0, 0), e.g. at j = (0, 30, 0, 60, 0, 90, 0) degrees.
-->
<robot name="kuka_lwr4">
  <link name="lwr_link_0">
    <collision>
      <origin xyz="0 0 0.0575" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.105"/></geometry>
    </collision>
  </link>

  <joint name="lwr_joint_1" type="revolute">
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <parent link="lwr_link_0"/>
    <child link="lwr_link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="176" velocity="1.92"/>
  </joint>
  <link name="lwr_link_1">
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.18"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.20" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>

  <joint name="lwr_joint_2" type="revolute">
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <parent link="lwr_link_1"/>
    <child link="lwr_link_2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09440" upper="2.09440" effort="176" velocity="1.92"/>
  </joint>
  <link name="lwr_link_2">
    <collision>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.18"/></geometry>
    </collision>
  </link>

  <joint name="lwr_joint_3" type="revolute">
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <parent link="lwr_link_2"/>
    <child link="lwr_link_3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="100" velocity="2.23"/>
  </joint>
  <link name="lwr_link_3">
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.18"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.20" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>

  <joint name="lwr_joint_4" type="revolute">
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <parent link="lwr_link_3"/>
    <child link="lwr_link_4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09440" upper="2.09440" effort="100" velocity="2.23"/>
  </joint>
  <link name="lwr_link_4">
    <collision>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.18"/></geometry>
    </collision>
  </link>

  <joint name="lwr_joint_5" type="revolute">
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <parent link="lwr_link_4"/>
    <child link="lwr_link_5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="100" velocity="3.56"/>
  </joint>
  <link name="lwr_link_5">
    <collision>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.17"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.19" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>

  <joint name="lwr_joint_6" type="revolute">
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <parent link="lwr_link_5"/>
    <child link="lwr_link_6"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.09440" upper="2.09440" effort="30" velocity="3.21"/>
  </joint>
  <link name="lwr_link_6">
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="lwr_joint_7" type="revolute">
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <parent link="lwr_link_6"/>
    <child link="lwr_link_7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="30" velocity="3.21"/>
  </joint>
  <!-- The flange: its frame is on the flange face. -->
  <link name="lwr_link_7">
    <collision>
      <origin xyz="0 0 -0.006" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.012"/></geometry>
    </collision>
  </link>

  <!-- The gripper: palm 0.06 x 0.12 x 0.05 m, two fingers 0.02 x 0.015 x 0.08 m, open 0.075 m. -->
  <joint name="tool_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="lwr_link_7"/>
    <child link="tool_link"/>
  </joint>
  <link name="tool_link">
    <collision>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><box size="0.06 0.12 0.05"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.045 0.09" rpy="0 0 0"/>
      <geometry><box size="0.02 0.015 0.08"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.045 0.09" rpy="0 0 0"/>
      <geometry><box size="0.02 0.015 0.08"/></geometry>
    </collision>
  </link>

  <!-- Turned 180 degrees about the tool axis (the gripper is symmetric), so that the workcell's
       "pointing down" orientation (0, 1, 0, 0) is reached with j7 = 0 in front of the robot,
       the middle of j7's range rather than its end. -->
  <joint name="tcp_joint" type="fixed">
    <origin xyz="0 0 0.12" rpy="0 0 3.14159265358979"/>
    <parent link="tool_link"/>
    <child link="tcp"/>
  </joint>
  <link name="tcp"/>
</robot>
