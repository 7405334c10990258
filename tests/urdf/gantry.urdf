<?xml version="1.0"?>
<!-- a Cartesian gantry (prismatic x, y, then z downward) with a rotary tool axis on the
     z ram's line (antiparallel to the z slide: coincident axes) and a tilted tool.
     Written for dhsolve's tests after the layout of a typical 3-axis gantry robot. -->
<robot name="gantry">
  <link name="frame"/>
  <joint name="frame_to_rail" type="fixed">
    <parent link="frame"/>
    <child link="rail"/>
    <origin xyz="0.5 -0.2 1.8" rpy="0 0 0.3"/>
  </joint>
  <link name="rail"/>
  <joint name="x" type="prismatic">
    <parent link="rail"/>
    <child link="bridge"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="3" effort="500" velocity="1"/>
  </joint>
  <link name="bridge">
    <inertial>
      <origin xyz="0 0.8 0.1" rpy="0 0 0"/>
      <mass value="40"/>
      <inertia ixx="9" ixy="0" ixz="0" iyy="0.5" iyz="0.1" izz="9"/>
    </inertial>
  </link>
  <joint name="y" type="prismatic">
    <parent link="bridge"/>
    <child link="carriage"/>
    <origin xyz="0 0 -0.15" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.6" effort="300" velocity="1"/>
  </joint>
  <link name="carriage">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0 0 0"/>
      <mass value="12"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
    </inertial>
  </link>
  <joint name="z" type="prismatic">
    <parent link="carriage"/>
    <child link="ram"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="1.2" effort="300" velocity="0.5"/>
  </joint>
  <link name="ram">
    <inertial>
      <origin xyz="0 0 -0.4" rpy="0 0 0"/>
      <mass value="8"/>
      <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="c" type="continuous">
    <parent link="ram"/>
    <child link="spindle"/>
    <origin xyz="0 0 -0.9" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="spindle">
    <inertial>
      <origin xyz="0.01 0 -0.05" rpy="0.3 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="spindle"/>
    <child link="tcp"/>
    <origin xyz="0.05 0 -0.12" rpy="0 0.5 0"/>
  </joint>
  <link name="tcp"/>
</robot>
