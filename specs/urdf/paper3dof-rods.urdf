<?xml version="1.0"?>
<!-- paper3dof-rods as a URDF: the same robot as specs/paper3dof-rods.yaml (see its header
     for where the numbers come from), described with z-up link frames instead of DH.
     Waist about z; shoulder and elbow about -y (the same sense as the DH z1 = -y0 axis);
     each arm link a uniform rod of 0.782 kg and 0.23 m along its z axis; the arm is straight
     up at zero angles; the "tip" link marks the end of link 3 (the tool frame).
     The paper gives the waist only its inertia about the vertical axis, 0.0213 kg m^2; its
     Ixx = Iyy = 0.0213/2 (a flat disc) make the tensor one a rigid body can have (the
     triangle inequality Ixx + Iyy >= Izz) and change no torque: the waist turns about the
     fixed vertical axis only, so only its Izz enters the dynamics. -->
<robot name="paper3dof-rods">
  <link name="base"/>
  <link name="waist">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0.01065" ixy="0" ixz="0" iyy="0.01065" iyz="0" izz="0.0213"/>
    </inertial>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 0.115" rpy="0 0 0"/>
      <mass value="0.782"/>
      <inertia ixx="0.003447316666666667" ixy="0" ixz="0" iyy="0.003447316666666667" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.115" rpy="0 0 0"/>
      <mass value="0.782"/>
      <inertia ixx="0.003447316666666667" ixy="0" ixz="0" iyy="0.003447316666666667" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="tip"/>
  <joint name="waist_joint" type="revolute">
    <parent link="base"/>
    <child link="waist"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1416" upper="3.1416" effort="10" velocity="10"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="waist"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="10" velocity="10"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.23" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="10" velocity="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="forearm"/>
    <child link="tip"/>
    <origin xyz="0 0 0.23" rpy="0 0 0"/>
  </joint>
</robot>
