<?xml version="1.0"?>
<!--
  The PAMINSA (Arakelian, Guégan, Briot, DETC2005-84679) as a kinematic tree: the M4 carriage,
  three pantograph legs and the platform, which hangs from leg 1 through B5 (joints 5 and 6).
  Legs 2 and 3 meet the platform at their points P5 (a point closure each).
  Every dimension and inertial is an argument; paminsa_pin.description feeds them from
  PaminsaParameters.  The cut frames closedloopN_A / closedloopN_B and the motor joints are
  listed in the sidecar paminsa.yaml (Gepetto example-parallel-robots convention).
  Units: m, kg, kg·m², rad.
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="paminsa">
  <xacro:include filename="leg.xacro"/>

  <xacro:arg name="k" default="3.0"/>
  <xacro:arg name="R_b" default="0.35"/>
  <xacro:arg name="R_pl" default="0.1"/>
  <xacro:arg name="l_B1" default="0.308"/>
  <xacro:arg name="l_B2" default="0.442"/>
  <xacro:arg name="l_B3" default="0.42"/>
  <xacro:arg name="l_B4" default="0.63"/>
  <xacro:arg name="l_B5" default="0.0275"/>
  <xacro:arg name="l_B10" default="0.3635"/>
  <xacro:arg name="m2" default="0.214"/>
  <xacro:arg name="m3" default="0.338"/>
  <xacro:arg name="m4" default="0.262"/>
  <xacro:arg name="m5" default="0.233"/>
  <xacro:arg name="m7" default="0.28"/>
  <xacro:arg name="m8" default="0.305"/>
  <xacro:arg name="m9" default="0.259"/>
  <xacro:arg name="m_pl" default="2.301"/>
  <xacro:arg name="m_B1" default="1.221"/>
  <xacro:arg name="m_B2" default="0.921"/>
  <xacro:arg name="m_B3" default="0.406"/>
  <xacro:arg name="m_B4" default="0.672"/>
  <xacro:arg name="m_B7" default="0.107"/>
  <xacro:arg name="m_B8" default="0.403"/>
  <xacro:arg name="m_B10" default="0.436"/>
  <xacro:arg name="I_B3_XX" default="0.0038"/>
  <xacro:arg name="I_B3_YY" default="0.02"/>
  <xacro:arg name="I_B4_XX" default="0.0012"/>
  <xacro:arg name="I_B4_YY" default="0.048"/>
  <xacro:arg name="I_B7_XX" default="0.0008"/>
  <xacro:arg name="I_B7_YY" default="0.003"/>
  <xacro:arg name="I_B8_XX" default="0.0024"/>
  <xacro:arg name="I_B8_YY" default="0.02"/>
  <xacro:arg name="I_B2" default="0.003"/>
  <xacro:arg name="I_B10" default="0.02"/>
  <xacro:arg name="I_pl" default="0.015"/>
  <!-- CHOICE: inertias the paper does not give and the motion never excites -->
  <xacro:arg name="I_axial" default="1e-05"/>
  <!-- CHOICE: half-length of the joint-3 hinge, distance of its second closure point -->
  <xacro:arg name="hinge" default="0.05"/>
  <xacro:arg name="cw1_location" default="none"/>
  <xacro:arg name="cw1_mass" default="0"/>
  <xacro:arg name="cw1_d" default="0"/>
  <xacro:arg name="cw2_location" default="none"/>
  <xacro:arg name="cw2_mass" default="0"/>
  <xacro:arg name="cw2_d" default="0"/>
  <xacro:arg name="cw3_location" default="none"/>
  <xacro:arg name="cw3_mass" default="0"/>
  <xacro:arg name="cw3_d" default="0"/>

  <xacro:property name="k_mag" value="${float($(arg k))}"/>
  <xacro:property name="R_b" value="${float($(arg R_b))}"/>
  <xacro:property name="R_pl" value="${float($(arg R_pl))}"/>
  <xacro:property name="l_B1" value="${float($(arg l_B1))}"/>
  <xacro:property name="l_B2" value="${float($(arg l_B2))}"/>
  <xacro:property name="l_B3" value="${float($(arg l_B3))}"/>
  <xacro:property name="l_B4" value="${float($(arg l_B4))}"/>
  <xacro:property name="l_B5" value="${float($(arg l_B5))}"/>
  <xacro:property name="l_B10" value="${float($(arg l_B10))}"/>
  <!-- the parallelogram 8-9-4-7 fixes these two -->
  <xacro:property name="l_B8" value="${l_B3}"/>
  <xacro:property name="l_B7" value="${l_B4/k_mag}"/>
  <xacro:property name="m2" value="${float($(arg m2))}"/>
  <xacro:property name="m3" value="${float($(arg m3))}"/>
  <xacro:property name="m4" value="${float($(arg m4))}"/>
  <xacro:property name="m5" value="${float($(arg m5))}"/>
  <xacro:property name="m7" value="${float($(arg m7))}"/>
  <xacro:property name="m8" value="${float($(arg m8))}"/>
  <xacro:property name="m9" value="${float($(arg m9))}"/>
  <xacro:property name="m_pl" value="${float($(arg m_pl))}"/>
  <xacro:property name="m_B1" value="${float($(arg m_B1))}"/>
  <xacro:property name="m_B2" value="${float($(arg m_B2))}"/>
  <xacro:property name="m_B3" value="${float($(arg m_B3))}"/>
  <xacro:property name="m_B4" value="${float($(arg m_B4))}"/>
  <xacro:property name="m_B7" value="${float($(arg m_B7))}"/>
  <xacro:property name="m_B8" value="${float($(arg m_B8))}"/>
  <xacro:property name="m_B10" value="${float($(arg m_B10))}"/>
  <xacro:property name="I_B3_XX" value="${float($(arg I_B3_XX))}"/>
  <xacro:property name="I_B3_YY" value="${float($(arg I_B3_YY))}"/>
  <xacro:property name="I_B4_XX" value="${float($(arg I_B4_XX))}"/>
  <xacro:property name="I_B4_YY" value="${float($(arg I_B4_YY))}"/>
  <xacro:property name="I_B7_XX" value="${float($(arg I_B7_XX))}"/>
  <xacro:property name="I_B7_YY" value="${float($(arg I_B7_YY))}"/>
  <xacro:property name="I_B8_XX" value="${float($(arg I_B8_XX))}"/>
  <xacro:property name="I_B8_YY" value="${float($(arg I_B8_YY))}"/>
  <xacro:property name="I_B2" value="${float($(arg I_B2))}"/>
  <xacro:property name="I_B10" value="${float($(arg I_B10))}"/>
  <xacro:property name="I_pl" value="${float($(arg I_pl))}"/>
  <xacro:property name="I_axial" value="${float($(arg I_axial))}"/>
  <xacro:property name="hinge" value="${float($(arg hinge))}"/>
  <!-- actuator axes e_k and angles (docs/machine.md) -->
  <xacro:property name="ex1" value="${-sqrt(3)/2*R_b}"/>
  <xacro:property name="ey1" value="${-R_b/2}"/>
  <xacro:property name="ex2" value="${sqrt(3)/2*R_b}"/>
  <xacro:property name="ey2" value="${-R_b/2}"/>
  <xacro:property name="ex3" value="0"/>
  <xacro:property name="ey3" value="${R_b}"/>
  <xacro:property name="gamma1" value="${7*pi/6}"/>
  <xacro:property name="gamma2" value="${-pi/6}"/>
  <xacro:property name="gamma3" value="${pi/2}"/>

  <link name="base_link"/>

  <!-- joint 1: the linear actuator M4, carriage at height Z (B1 of every leg rides it) -->
  <joint name="joint1" type="prismatic">
    <parent link="base_link"/>
    <child link="carriage"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.0" upper="2.0" effort="2000" velocity="2"/>
  </joint>
  <link name="carriage">
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="${1.9*R_b} ${1.9*R_b} 0.02"/></geometry>
      <material name="carriage"><color rgba="0.55 0.55 0.6 0.6"/></material>
    </visual>
  </link>

  <xacro:pantograph_leg k="1" ex="${ex1}" ey="${ey1}" beta_off="${pi/6}" cl="1"/>
  <xacro:pantograph_leg k="2" ex="${ex2}" ey="${ey2}" beta_off="${5*pi/6}" cl="4"/>
  <xacro:pantograph_leg k="3" ex="${ex3}" ey="${ey3}" beta_off="${3*pi/2}" cl="7"/>

  <!-- leg 1 carries the platform: joint 5 (pin about n_1), massless B5, joint 6 (vertical) -->
  <joint name="leg1_joint5" type="revolute">
    <parent link="leg1_B4"/>
    <child link="leg1_B5"/>
    <origin xyz="${l_B4} 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="${-2*pi}" upper="${2*pi}" effort="0" velocity="10"/>
  </joint>
  <link name="leg1_B5">
    <visual>
      <origin xyz="0 0 ${-l_B5/2}" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="${l_B5}"/></geometry>
      <material name="b5"><color rgba="0.3 0.3 0.3 1"/></material>
    </visual>
  </link>
  <joint name="leg1_joint6" type="revolute">
    <parent link="leg1_B5"/>
    <child link="leg1_P6"/>
    <origin xyz="0 0 ${-l_B5}" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="${-2*pi}" upper="${2*pi}" effort="0" velocity="10"/>
  </joint>
  <link name="leg1_P6"/>
  <!-- the platform frame: origin at the platform centre (its centre of mass), axes R_z(θ) -->
  <joint name="platform_fixed" type="fixed">
    <parent link="leg1_P6"/>
    <child link="platform"/>
    <origin xyz="${-R_pl*cos(gamma1)} ${-R_pl*sin(gamma1)} 0" rpy="0 0 0"/>
  </joint>
  <link name="platform">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="${m_pl}"/>
      <!-- I_pl about the vertical; a thin disc's I_pl/2 about horizontal axes (never excited) -->
      <inertia ixx="${I_pl/2}" ixy="0" ixz="0" iyy="${I_pl/2}" iyz="0" izz="${I_pl}"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="${R_pl*1.15}" length="0.012"/></geometry>
      <material name="platform"><color rgba="0.85 0.1 0.45 1"/></material>
    </visual>
    <!-- B5 of legs 2 and 3 (massless, rigidly vertical between P6_k and P5_k) -->
    <visual>
      <origin xyz="${R_pl*cos(gamma2)} ${R_pl*sin(gamma2)} ${l_B5/2}" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="${l_B5}"/></geometry>
      <material name="b5"><color rgba="0.3 0.3 0.3 1"/></material>
    </visual>
    <visual>
      <origin xyz="${R_pl*cos(gamma3)} ${R_pl*sin(gamma3)} ${l_B5/2}" rpy="0 0 0"/>
      <geometry><cylinder radius="0.008" length="${l_B5}"/></geometry>
      <material name="b5"><color rgba="0.3 0.3 0.3 1"/></material>
    </visual>
  </link>

  <!-- closures at P5 of legs 2 and 3: tip of B4 ≡ the platform point above P6_k -->
  <!-- A on the platform, so the rows are (x, y, z) of the platform frame -->
  <xacro:point_link name="closedloop10_A" parent="platform"
                    xyz="${R_pl*cos(gamma2)} ${R_pl*sin(gamma2)} ${l_B5}" mass="0"/>
  <xacro:point_link name="closedloop10_B" parent="leg2_B4" xyz="${l_B4} 0 0" mass="0"/>
  <xacro:point_link name="closedloop11_A" parent="platform"
                    xyz="${R_pl*cos(gamma3)} ${R_pl*sin(gamma3)} ${l_B5}" mass="0"/>
  <xacro:point_link name="closedloop11_B" parent="leg3_B4" xyz="${l_B4} 0 0" mass="0"/>

  <xacro:counterweight k="1" location="$(arg cw1_location)" mass="${float($(arg cw1_mass))}" d="${float($(arg cw1_d))}"/>
  <xacro:counterweight k="2" location="$(arg cw2_location)" mass="${float($(arg cw2_mass))}" d="${float($(arg cw2_d))}"/>
  <xacro:counterweight k="3" location="$(arg cw3_location)" mass="${float($(arg cw3_mass))}" d="${float($(arg cw3_d))}"/>
</robot>
