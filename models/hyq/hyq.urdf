<?xml version="1.0"?>
<!--
  HyQ (IIT Dynamic Legged Systems lab) robot description for rcf.
  Written for rcf from the numbers of hyq_no_sensors.urdf in example-robot-data 6.0.0
  (upstream: https://github.com/iit-DLSLab/hyq-description, Apache-2.0; see LICENSE-Apache-2.0.txt).
  Kinematics, limits, damping and inertias are unchanged. Geometry is primitives only: no meshes;
  the trunk collision box (1.0 x 0.34 x 0.18 m) is our addition (HyQ design paper). See README.md.
  Units: m, kg, rad, s, N m, kg m^2. Trunk frame: x forward, y left, z up.
-->
<robot name="hyq">
  <material name="grey">
    <color rgba="0.6 0.6 0.6 1"/>
  </material>
  <material name="black">
    <color rgba="0 0 0 1"/>
  </material>

  <!-- Root: dummy base link (1e-6 kg), rigidly holding the trunk. -->
  <link name="base_link">
    <inertial>
      <mass value="1e-6"/>
      <inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/>
    </inertial>
  </link>

  <joint name="floating_base" type="fixed">
    <parent link="base_link"/>
    <child link="trunk"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <!-- Trunk with the hydraulic system. -->
  <link name="trunk">
    <inertial>
      <origin xyz="0.056 0.0215 0.00358" rpy="0 0 0"/>
      <mass value="60.96"/>
      <inertia ixx="1.5725937" ixy="0.028375" ixz="-0.203139" iyy="8.5015928" iyz="-0.004462" izz="9.1954911"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="1.0 0.34 0.18"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="1.0 0.34 0.18"/>
      </geometry>
    </collision>
  </link>

  <!-- ===== LF leg (left front) ===== -->
  <!-- HAA: hip abduction/adduction -->
  <joint name="lf_haa_joint" type="revolute">
    <parent link="trunk"/>
    <child link="lf_hipassembly"/>
    <origin xyz="0.3735 0.207 0" rpy="0 1.57079632679 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2217304764" upper="0.436332312999" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lf_hipassembly">
    <inertial>
      <origin xyz="0.04263 0.0 0.16931" rpy="0 0 0"/>
      <mass value="2.93"/>
      <inertia ixx="0.05071" ixy="-4e-05" ixz="-0.00159" iyy="0.05486" iyz="-5e-05" izz="0.00571"/>
    </inertial>
  </link>
  <!-- HFE: hip flexion/extension -->
  <joint name="lf_hfe_joint" type="revolute">
    <parent link="lf_hipassembly"/>
    <child link="lf_upperleg"/>
    <origin xyz="0.08 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.872664625997" upper="1.2217304764" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lf_upperleg">
    <inertial>
      <origin xyz="0.15074 -0.02625 0.0" rpy="0 0 0"/>
      <mass value="2.638"/>
      <inertia ixx="0.00368" ixy="-0.00302" ixz="0.0001" iyy="0.02719" iyz="2e-05" izz="0.02811"/>
    </inertial>
  </link>
  <!-- KFE: knee flexion/extension -->
  <joint name="lf_kfe_joint" type="revolute">
    <parent link="lf_upperleg"/>
    <child link="lf_lowerleg"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.44346095279" upper="-0.349065850399" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lf_lowerleg">
    <inertial>
      <origin xyz="0.1254 4e-05 -0.0001" rpy="0 0 0"/>
      <mass value="0.881"/>
      <inertia ixx="0.00047" ixy="6e-05" ixz="-1e-05" iyy="0.01256" iyz="-0.0" izz="0.01233"/>
    </inertial>
    <!-- shank: cylinder along the link x axis, from the knee to the foot centre -->
    <visual>
      <origin xyz="0.173 0 0" rpy="0 -1.57079632679 0"/>
      <geometry>
        <cylinder length="0.346" radius="0.02"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.173 0 0" rpy="0 -1.57079632679 0"/>
      <geometry>
        <cylinder length="0.346" radius="0.02"/>
      </geometry>
    </collision>
  </link>
  <!-- Foot: fixed frame at the centre of the foot sphere -->
  <joint name="lf_foot_joint" type="fixed">
    <parent link="lf_lowerleg"/>
    <child link="lf_foot"/>
    <origin xyz="0.346 0 0" rpy="1.57079632679 0 -1.57079632679"/>
  </joint>
  <link name="lf_foot">
    <inertial>
      <mass value="1e-6"/>
      <inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02175"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02175"/>
      </geometry>
    </collision>
  </link>

  <!-- ===== RF leg (right front) ===== -->
  <!-- HAA: hip abduction/adduction -->
  <joint name="rf_haa_joint" type="revolute">
    <parent link="trunk"/>
    <child link="rf_hipassembly"/>
    <origin xyz="0.3735 -0.207 0" rpy="0 1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2217304764" upper="0.436332312999" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rf_hipassembly">
    <inertial>
      <origin xyz="0.04263 -0.0 -0.16931" rpy="0 0 0"/>
      <mass value="2.93"/>
      <inertia ixx="0.05071" ixy="4e-05" ixz="0.00159" iyy="0.05486" iyz="-5e-05" izz="0.00571"/>
    </inertial>
  </link>
  <!-- HFE: hip flexion/extension -->
  <joint name="rf_hfe_joint" type="revolute">
    <parent link="rf_hipassembly"/>
    <child link="rf_upperleg"/>
    <origin xyz="0.08 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.872664625997" upper="1.2217304764" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rf_upperleg">
    <inertial>
      <origin xyz="0.15074 -0.02625 0.0" rpy="0 0 0"/>
      <mass value="2.638"/>
      <inertia ixx="0.00368" ixy="-0.00302" ixz="0.0001" iyy="0.02719" iyz="2e-05" izz="0.02811"/>
    </inertial>
  </link>
  <!-- KFE: knee flexion/extension -->
  <joint name="rf_kfe_joint" type="revolute">
    <parent link="rf_upperleg"/>
    <child link="rf_lowerleg"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.44346095279" upper="-0.349065850399" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rf_lowerleg">
    <inertial>
      <origin xyz="0.1254 4e-05 -0.0001" rpy="0 0 0"/>
      <mass value="0.881"/>
      <inertia ixx="0.00047" ixy="6e-05" ixz="-1e-05" iyy="0.01256" iyz="-0.0" izz="0.01233"/>
    </inertial>
    <!-- shank: cylinder along the link x axis, from the knee to the foot centre -->
    <visual>
      <origin xyz="0.173 0 0" rpy="0 -1.57079632679 0"/>
      <geometry>
        <cylinder length="0.346" radius="0.02"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.173 0 0" rpy="0 -1.57079632679 0"/>
      <geometry>
        <cylinder length="0.346" radius="0.02"/>
      </geometry>
    </collision>
  </link>
  <!-- Foot: fixed frame at the centre of the foot sphere -->
  <joint name="rf_foot_joint" type="fixed">
    <parent link="rf_lowerleg"/>
    <child link="rf_foot"/>
    <origin xyz="0.346 0 0" rpy="1.57079632679 0 -1.57079632679"/>
  </joint>
  <link name="rf_foot">
    <inertial>
      <mass value="1e-6"/>
      <inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02175"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02175"/>
      </geometry>
    </collision>
  </link>

  <!-- ===== LH leg (left hind) ===== -->
  <!-- HAA: hip abduction/adduction -->
  <joint name="lh_haa_joint" type="revolute">
    <parent link="trunk"/>
    <child link="lh_hipassembly"/>
    <origin xyz="-0.3735 0.207 0" rpy="0 1.57079632679 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2217304764" upper="0.436332312999" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lh_hipassembly">
    <inertial>
      <origin xyz="0.04263 -0.0 -0.16931" rpy="0 0 0"/>
      <mass value="2.93"/>
      <inertia ixx="0.05071" ixy="4e-05" ixz="0.00159" iyy="0.05486" iyz="-5e-05" izz="0.00571"/>
    </inertial>
  </link>
  <!-- HFE: hip flexion/extension -->
  <joint name="lh_hfe_joint" type="revolute">
    <parent link="lh_hipassembly"/>
    <child link="lh_upperleg"/>
    <origin xyz="0.08 0 0" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2217304764" upper="0.872664625997" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lh_upperleg">
    <inertial>
      <origin xyz="0.15074 0.02625 0.0" rpy="0 0 0"/>
      <mass value="2.638"/>
      <inertia ixx="0.00368" ixy="0.00302" ixz="-0.0001" iyy="0.02719" iyz="2e-05" izz="0.02811"/>
    </inertial>
  </link>
  <!-- KFE: knee flexion/extension -->
  <joint name="lh_kfe_joint" type="revolute">
    <parent link="lh_upperleg"/>
    <child link="lh_lowerleg"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.349065850399" upper="2.44346095279" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="lh_lowerleg">
    <inertial>
      <origin xyz="0.1254 -4e-05 0.0001" rpy="0 0 0"/>
      <mass value="0.881"/>
      <inertia ixx="0.00047" ixy="-6e-05" ixz="1e-05" iyy="0.01256" iyz="-0.0" izz="0.01233"/>
    </inertial>
    <!-- shank: cylinder along the link x axis, from the knee to the foot centre -->
    <visual>
      <origin xyz="0.173 0 0" rpy="0 -1.57079632679 0"/>
      <geometry>
        <cylinder length="0.346" radius="0.02"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.173 0 0" rpy="0 -1.57079632679 0"/>
      <geometry>
        <cylinder length="0.346" radius="0.02"/>
      </geometry>
    </collision>
  </link>
  <!-- Foot: fixed frame at the centre of the foot sphere -->
  <joint name="lh_foot_joint" type="fixed">
    <parent link="lh_lowerleg"/>
    <child link="lh_foot"/>
    <origin xyz="0.346 0 0" rpy="1.57079632679 0 -1.57079632679"/>
  </joint>
  <link name="lh_foot">
    <inertial>
      <mass value="1e-6"/>
      <inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02175"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02175"/>
      </geometry>
    </collision>
  </link>

  <!-- ===== RH leg (right hind) ===== -->
  <!-- HAA: hip abduction/adduction -->
  <joint name="rh_haa_joint" type="revolute">
    <parent link="trunk"/>
    <child link="rh_hipassembly"/>
    <origin xyz="-0.3735 -0.207 0" rpy="0 1.57079632679 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2217304764" upper="0.436332312999" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rh_hipassembly">
    <inertial>
      <origin xyz="0.04263 0.0 0.16931" rpy="0 0 0"/>
      <mass value="2.93"/>
      <inertia ixx="0.05071" ixy="-4e-05" ixz="-0.00159" iyy="0.05486" iyz="-5e-05" izz="0.00571"/>
    </inertial>
  </link>
  <!-- HFE: hip flexion/extension -->
  <joint name="rh_hfe_joint" type="revolute">
    <parent link="rh_hipassembly"/>
    <child link="rh_upperleg"/>
    <origin xyz="0.08 0 0" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2217304764" upper="0.872664625997" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rh_upperleg">
    <inertial>
      <origin xyz="0.15074 0.02625 0.0" rpy="0 0 0"/>
      <mass value="2.638"/>
      <inertia ixx="0.00368" ixy="0.00302" ixz="-0.0001" iyy="0.02719" iyz="2e-05" izz="0.02811"/>
    </inertial>
  </link>
  <!-- KFE: knee flexion/extension -->
  <joint name="rh_kfe_joint" type="revolute">
    <parent link="rh_upperleg"/>
    <child link="rh_lowerleg"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.349065850399" upper="2.44346095279" effort="150" velocity="12.0"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="rh_lowerleg">
    <inertial>
      <origin xyz="0.1254 -4e-05 0.0001" rpy="0 0 0"/>
      <mass value="0.881"/>
      <inertia ixx="0.00047" ixy="-6e-05" ixz="1e-05" iyy="0.01256" iyz="-0.0" izz="0.01233"/>
    </inertial>
    <!-- shank: cylinder along the link x axis, from the knee to the foot centre -->
    <visual>
      <origin xyz="0.173 0 0" rpy="0 -1.57079632679 0"/>
      <geometry>
        <cylinder length="0.346" radius="0.02"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0.173 0 0" rpy="0 -1.57079632679 0"/>
      <geometry>
        <cylinder length="0.346" radius="0.02"/>
      </geometry>
    </collision>
  </link>
  <!-- Foot: fixed frame at the centre of the foot sphere -->
  <joint name="rh_foot_joint" type="fixed">
    <parent link="rh_lowerleg"/>
    <child link="rh_foot"/>
    <origin xyz="0.346 0 0" rpy="1.57079632679 0 -1.57079632679"/>
  </joint>
  <link name="rh_foot">
    <inertial>
      <mass value="1e-6"/>
      <inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02175"/>
      </geometry>
      <material name="black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02175"/>
      </geometry>
    </collision>
  </link>

  <!-- IMU frame on the trunk (0.018 kg point mass, zero rotational inertia) -->
  <joint name="trunk_imu_joint" type="fixed">
    <parent link="trunk"/>
    <child link="trunk_imu"/>
    <origin xyz="0.290 0.000 0.0999214" rpy="0 -3.14159265359 0"/>
  </joint>
  <link name="trunk_imu">
    <inertial>
      <origin xyz="-0.00020 0.00010 0.00110" rpy="0 0 0"/>
      <mass value="0.018"/>
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0"/>
    </inertial>
  </link>
</robot>
