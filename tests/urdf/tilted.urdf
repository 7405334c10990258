<?xml version="1.0"?>
<!-- a 6-joint arm on a tilted mount: the first axis tilted (an axis not of unit length,
     origins with rpy), then a parallel axis, an antiparallel one, two coincident axes (a
     revolute after a prismatic on one line), skew axes and a continuous wrist.  Written for
     dhsolve's tests. -->
<robot name="tilted">
  <link name="base"/>
  <joint name="mount" type="fixed">
    <parent link="base"/>
    <child link="plate"/>
    <origin xyz="0.1 0.2 0.05" rpy="0.2 -0.1 0.4"/>
  </joint>
  <link name="plate">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.08"/>
    </inertial>
  </link>
  <joint name="turn" type="revolute">
    <parent link="plate"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0.3 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.05 0.02 0.1" rpy="0.1 0.2 0.3"/>
      <mass value="3"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0005" izz="0.01"/>
    </inertial>
  </link>
  <joint name="parallel" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.3 0.05 0.2" rpy="0 0 0.7"/>
    <axis xyz="0.3 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="anti" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <axis xyz="-0.3 0 -1"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0.05 0.01 -0.02" rpy="0 0.4 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="l3"/>
    <child link="l4"/>
    <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.3" effort="10" velocity="1"/>
  </joint>
  <link name="l4">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0005"/>
    </inertial>
  </link>
  <joint name="roll" type="revolute">
    <parent link="l4"/>
    <child link="l5"/>
    <origin xyz="0 0 0.15" rpy="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <link name="l5">
    <inertial>
      <origin xyz="0 0.02 0.03" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0007" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <joint name="wrist" type="continuous">
    <parent link="l5"/>
    <child link="l6"/>
    <origin xyz="0.03 0.04 0.06" rpy="0.3 -0.6 0.2"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="l6">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="flange" type="fixed">
    <parent link="l6"/>
    <child link="tip"/>
    <origin xyz="0 0.05 0.01" rpy="0.1 0.2 0.3"/>
  </joint>
  <link name="tip"/>
</robot>
