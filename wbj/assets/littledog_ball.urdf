<?xml version="1.0"?>
<!-- LittleDog, written by derivations/urdf.py from wbj/model.py. Do not edit:
     run `python -m derivations` instead. SI units; body frame x forward, y left, z up. -->
<robot name="littledog">
  <material name="body"><color rgba="0.55 0.55 0.6 1"/></material>
  <material name="leg"><color rgba="0.25 0.25 0.28 1"/></material>
  <material name="foot"><color rgba="0.1 0.1 0.1 1"/></material>
  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.001625" ixy="0" ixz="0" iyy="0.009178" iyz="0" izz="0.008794"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.08 0.05"/></geometry>
      <material name="body"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.24 0.08 0.05"/></geometry>
    </collision>
  </link>
  <link name="FL_hip">
    <inertial>
      <origin xyz="0 0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="FL_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
      <material name="leg"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
    </collision>
  </link>
  <link name="FL_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="-0.01325 0 -0.04925" rpy="0 -2.87878 0"/>
      <geometry><cylinder radius="0.008" length="0.102002"/></geometry>
      <material name="leg"/>
    </visual>
    <collision>
      <origin xyz="-0.010652 0 -0.0395934" rpy="0 -2.87878 0"/>
      <geometry><cylinder radius="0.008" length="0.0820025"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="foot"/>
    </visual>
    <collision>
      <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
    </collision>
  </link>
  <joint name="FL_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="FL_hip"/>
    <origin xyz="0.101 0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="20"/>
  </joint>
  <joint name="FL_hip_pitch" type="revolute">
    <parent link="FL_hip"/>
    <child link="FL_upper_leg"/>
    <origin xyz="0 0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.5" upper="2.4" effort="2.5" velocity="20"/>
  </joint>
  <joint name="FL_knee" type="revolute">
    <parent link="FL_upper_leg"/>
    <child link="FL_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="1" effort="2.5" velocity="20"/>
  </joint>
  <link name="FR_hip">
    <inertial>
      <origin xyz="0 -0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="FR_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
      <material name="leg"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
    </collision>
  </link>
  <link name="FR_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="-0.01325 0 -0.04925" rpy="0 -2.87878 0"/>
      <geometry><cylinder radius="0.008" length="0.102002"/></geometry>
      <material name="leg"/>
    </visual>
    <collision>
      <origin xyz="-0.010652 0 -0.0395934" rpy="0 -2.87878 0"/>
      <geometry><cylinder radius="0.008" length="0.0820025"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="foot"/>
    </visual>
    <collision>
      <origin xyz="-0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
    </collision>
  </link>
  <joint name="FR_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="FR_hip"/>
    <origin xyz="0.101 -0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="20"/>
  </joint>
  <joint name="FR_hip_pitch" type="revolute">
    <parent link="FR_hip"/>
    <child link="FR_upper_leg"/>
    <origin xyz="0 -0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.5" upper="2.4" effort="2.5" velocity="20"/>
  </joint>
  <joint name="FR_knee" type="revolute">
    <parent link="FR_upper_leg"/>
    <child link="FR_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="1" effort="2.5" velocity="20"/>
  </joint>
  <link name="BL_hip">
    <inertial>
      <origin xyz="0 0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="BL_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
      <material name="leg"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
    </collision>
  </link>
  <link name="BL_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.01325 0 -0.04925" rpy="0 2.87878 0"/>
      <geometry><cylinder radius="0.008" length="0.102002"/></geometry>
      <material name="leg"/>
    </visual>
    <collision>
      <origin xyz="0.010652 0 -0.0395934" rpy="0 2.87878 0"/>
      <geometry><cylinder radius="0.008" length="0.0820025"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="foot"/>
    </visual>
    <collision>
      <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
    </collision>
  </link>
  <joint name="BL_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="BL_hip"/>
    <origin xyz="-0.101 0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="20"/>
  </joint>
  <joint name="BL_hip_pitch" type="revolute">
    <parent link="BL_hip"/>
    <child link="BL_upper_leg"/>
    <origin xyz="0 0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="3.5" effort="2.5" velocity="20"/>
  </joint>
  <joint name="BL_knee" type="revolute">
    <parent link="BL_upper_leg"/>
    <child link="BL_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="3.1" effort="2.5" velocity="20"/>
  </joint>
  <link name="BR_hip">
    <inertial>
      <origin xyz="0 -0.0029 0" rpy="0 0 0"/>
      <mass value="0.0623"/>
      <inertia ixx="4e-06" ixy="0" ixz="0" iyy="1.5e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
  </link>
  <link name="BR_upper_leg">
    <inertial>
      <origin xyz="0 0 -0.0166" rpy="0 0 0"/>
      <mass value="0.1279"/>
      <inertia ixx="8.2e-05" ixy="0" ixz="0" iyy="8.9e-05" iyz="0" izz="1.5e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
      <material name="leg"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.03755" rpy="0 3.14159 0"/>
      <geometry><cylinder radius="0.008" length="0.0751"/></geometry>
    </collision>
  </link>
  <link name="BR_lower_leg">
    <inertial>
      <origin xyz="0 0 -0.0202" rpy="0 0 0"/>
      <mass value="0.0464"/>
      <inertia ixx="3.8e-05" ixy="0" ixz="0" iyy="3.5e-05" iyz="0" izz="4e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.01325 0 -0.04925" rpy="0 2.87878 0"/>
      <geometry><cylinder radius="0.008" length="0.102002"/></geometry>
      <material name="leg"/>
    </visual>
    <collision>
      <origin xyz="0.010652 0 -0.0395934" rpy="0 2.87878 0"/>
      <geometry><cylinder radius="0.008" length="0.0820025"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
      <material name="foot"/>
    </visual>
    <collision>
      <origin xyz="0.0265 0 -0.0985" rpy="0 0 0"/>
      <geometry><sphere radius="0.011"/></geometry>
    </collision>
  </link>
  <joint name="BR_hip_roll" type="revolute">
    <parent link="body"/>
    <child link="BR_hip"/>
    <origin xyz="-0.101 -0.03625 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.6" upper="0.6" effort="2.5" velocity="20"/>
  </joint>
  <joint name="BR_hip_pitch" type="revolute">
    <parent link="BR_hip"/>
    <child link="BR_upper_leg"/>
    <origin xyz="0 -0.0236 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.4" upper="3.5" effort="2.5" velocity="20"/>
  </joint>
  <joint name="BR_knee" type="revolute">
    <parent link="BR_upper_leg"/>
    <child link="BR_lower_leg"/>
    <origin xyz="0 0 -0.0751" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="3.1" effort="2.5" velocity="20"/>
  </joint>
</robot>
