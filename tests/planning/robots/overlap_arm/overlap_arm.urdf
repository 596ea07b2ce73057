<?xml version="1.0"?>
<!-- A 6-joint arm written for robosched's tests (sphere and cylinder collision geometry, no
     meshes). Like the KUKA LBR iiwa's links 5 and 7, the collision spheres of forearm_link and
     wrist_2_link overlap at every configuration: wrist_2_link's sphere sits on the wrist
     centre, where the axes of wrist_1_joint and wrist_2_joint meet, and forearm_link's sphere
     reaches it. They are not adjacent (wrist_1_link lies between them), so only an SRDF
     (overlap_arm.srdf) or robot.allowed_collisions lets this robot validate. -->
<robot name="overlap_arm">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.08"/>
      <geometry><cylinder radius="0.08" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="1.5"/>
  </joint>
  <link name="shoulder_link">
    <collision>
      <origin xyz="0 0 0.05"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.11"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="100" velocity="1.5"/>
  </joint>
  <link name="upper_arm_link">
    <collision>
      <origin xyz="0 0 0.2"/>
      <geometry><cylinder radius="0.035" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 0 0.4"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="100" velocity="1.5"/>
  </joint>
  <link name="forearm_link">
    <collision>
      <origin xyz="0 0 0.2"/>
      <geometry><cylinder radius="0.03" length="0.26"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.37"/>
      <geometry><sphere radius="0.035"/></geometry>
    </collision>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 0.39"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="30" velocity="2.0"/>
  </joint>
  <link name="wrist_1_link"/>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="30" velocity="2.0"/>
  </joint>
  <link name="wrist_2_link">
    <collision>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="wrist_3_joint" type="continuous">
    <parent link="wrist_2_link"/>
    <child link="flange_link"/>
    <origin xyz="0 0 0.06"/>
    <axis xyz="0 0 1"/>
    <limit effort="30" velocity="2.5"/>
  </joint>
  <link name="flange_link">
    <collision>
      <origin xyz="0 0 0.01"/>
      <geometry><cylinder radius="0.02" length="0.02"/></geometry>
    </collision>
  </link>
</robot>
