<?xml version="1.0"?>
<!--
  One pantograph leg of the PAMINSA as a kinematic TREE (the leg: docs/pantograph.md; the tree
  and its closures: docs/pinocchio.md).

  Leg plane frame (the frame of B10 at θ_k = 0 rotated by θ_k): x = u_k (from the actuator
  axis towards point 5), z = up, y = −n_k.  In-plane pins turn about (0, −1, 0) = n_k, so a
  pin's angle is counter-clockwise in the leg's (r, h) plane.  Every bar's link frame has its
  x axis along the bar, its origin at the bar's proximal joint, so I_XX is the inertia about
  the bar and I_YY = I_ZZ the transverse one.

  Tree:  base - joint10 (M_k) - B10 - joint8p (slider) - slider - joint8_B8 - B8 - joint9 - B4
                                                         slider - joint8_B7 - B7 - joint7 - B3
         carriage - joint2 - B2
  Cut joints (closed by Pinocchio constraints, frames closedloopN_A / closedloopN_B):
    joint 4 (B3 end ↔ B4 at 1/k from 9): one point;
    joint 3 (B3 ↔ B2 at P3): a hinge about n_k, two points on the hinge axis.
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <xacro:macro name="bar_visual" params="length radius rgba">
    <visual>
      <origin xyz="${length/2} 0 0" rpy="0 ${pi/2} 0"/>
      <geometry><cylinder radius="${radius}" length="${fabs(length)}"/></geometry>
      <material name="bar_${rgba.replace(' ', '_')}"><color rgba="${rgba}"/></material>
    </visual>
  </xacro:macro>

  <!-- a point mass (or a mass-free frame when mass = 0) fixed to a parent link -->
  <xacro:macro name="point_link" params="name parent xyz mass rgba:='0.1 0.1 0.1 1' radius:=0.012">
    <joint name="${name}_fixed" type="fixed">
      <parent link="${parent}"/>
      <child link="${name}"/>
      <origin xyz="${xyz}" rpy="0 0 0"/>
    </joint>
    <link name="${name}">
      <xacro:if value="${mass > 0}">
        <inertial>
          <origin xyz="0 0 0" rpy="0 0 0"/>
          <mass value="${mass}"/>
          <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
        </inertial>
        <visual>
          <geometry><sphere radius="${radius}"/></geometry>
          <material name="mass_${rgba.replace(' ', '_')}"><color rgba="${rgba}"/></material>
        </visual>
      </xacro:if>
    </link>
  </xacro:macro>

  <xacro:macro name="pantograph_leg" params="k ex ey beta_off cl">
    <!-- cl: number of the first closure of this leg (closures cl, cl+1, cl+2) -->

    <!-- joint 10: rotating actuator M_k, vertical axis through e_k -->
    <joint name="leg${k}_joint10" type="revolute">
      <parent link="base_link"/>
      <child link="leg${k}_B10"/>
      <origin xyz="${ex} ${ey} 0" rpy="0 0 ${beta_off}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-pi}" upper="${pi}" effort="100" velocity="10"/>
    </joint>
    <link name="leg${k}_B10">
      <inertial>
        <!-- centre of mass l_B10/2 outboard (−u_k); only I_zz is ever excited -->
        <origin xyz="${-l_B10/2} 0 0" rpy="0 0 0"/>
        <mass value="${m_B10}"/>
        <inertia ixx="${I_axial}" ixy="0" ixz="0" iyy="${I_B10}" iyz="0" izz="${I_B10}"/>
      </inertial>
      <xacro:bar_visual length="${-l_B10}" radius="0.012" rgba="0.35 0.35 0.4 1"/>
    </link>

    <!-- joint 8': slider on the radial guide of B10 at h = 0, coordinate X4 < 0 -->
    <joint name="leg${k}_joint8p" type="prismatic">
      <parent link="leg${k}_B10"/>
      <child link="leg${k}_slider"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="1 0 0"/>
      <limit lower="${-l_B10}" upper="${l_B10}" effort="100" velocity="10"/>
    </joint>
    <link name="leg${k}_slider">
      <inertial>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <mass value="${m8}"/>
        <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
      </inertial>
      <visual>
        <geometry><box size="0.05 0.04 0.03"/></geometry>
        <material name="slider"><color rgba="0.9 0.55 0.1 1"/></material>
      </visual>
    </link>

    <!-- joint 8: B8 (8→9) and B7 (8→7) both pinned on the slider -->
    <joint name="leg${k}_joint8_B8" type="revolute">
      <parent link="leg${k}_slider"/>
      <child link="leg${k}_B8"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="${-2*pi}" upper="${2*pi}" effort="0" velocity="10"/>
    </joint>
    <link name="leg${k}_B8">
      <inertial>
        <origin xyz="${l_B8/2} 0 0" rpy="0 0 0"/>
        <mass value="${m_B8}"/>
        <inertia ixx="${I_B8_XX}" ixy="0" ixz="0" iyy="${I_B8_YY}" iyz="0" izz="${I_B8_YY}"/>
      </inertial>
      <xacro:bar_visual length="${l_B8}" radius="0.008" rgba="0.2 0.45 0.8 1"/>
    </link>
    <xacro:point_link name="leg${k}_m9" parent="leg${k}_B8" xyz="${l_B8} 0 0" mass="${m9}"/>

    <joint name="leg${k}_joint8_B7" type="revolute">
      <parent link="leg${k}_slider"/>
      <child link="leg${k}_B7"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="${-2*pi}" upper="${2*pi}" effort="0" velocity="10"/>
    </joint>
    <link name="leg${k}_B7">
      <inertial>
        <origin xyz="${l_B7/2} 0 0" rpy="0 0 0"/>
        <mass value="${m_B7}"/>
        <inertia ixx="${I_B7_XX}" ixy="0" ixz="0" iyy="${I_B7_YY}" iyz="0" izz="${I_B7_YY}"/>
      </inertial>
      <xacro:bar_visual length="${l_B7}" radius="0.008" rgba="0.2 0.45 0.8 1"/>
    </link>
    <xacro:point_link name="leg${k}_m7" parent="leg${k}_B7" xyz="${l_B7} 0 0" mass="${m7}"/>

    <!-- joint 9: B4 (9→4→5) on the end of B8 -->
    <joint name="leg${k}_joint9" type="revolute">
      <parent link="leg${k}_B8"/>
      <child link="leg${k}_B4"/>
      <origin xyz="${l_B8} 0 0" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="${-2*pi}" upper="${2*pi}" effort="0" velocity="10"/>
    </joint>
    <link name="leg${k}_B4">
      <inertial>
        <origin xyz="${l_B4/2} 0 0" rpy="0 0 0"/>
        <mass value="${m_B4}"/>
        <inertia ixx="${I_B4_XX}" ixy="0" ixz="0" iyy="${I_B4_YY}" iyz="0" izz="${I_B4_YY}"/>
      </inertial>
      <xacro:bar_visual length="${l_B4}" radius="0.01" rgba="0.15 0.6 0.3 1"/>
    </link>
    <xacro:point_link name="leg${k}_m4" parent="leg${k}_B4" xyz="${l_B4/k_mag} 0 0" mass="${m4}"/>
    <xacro:point_link name="leg${k}_m5" parent="leg${k}_B4" xyz="${l_B4} 0 0" mass="${m5}"/>

    <!-- joint 7: B3 (7→3→4) on the end of B7, parallel to B8 -->
    <joint name="leg${k}_joint7" type="revolute">
      <parent link="leg${k}_B7"/>
      <child link="leg${k}_B3"/>
      <origin xyz="${l_B7} 0 0" rpy="0 0 0"/>
      <axis xyz="0 -1 0"/>
      <limit lower="${-2*pi}" upper="${2*pi}" effort="0" velocity="10"/>
    </joint>
    <link name="leg${k}_B3">
      <inertial>
        <origin xyz="${l_B3/2} 0 0" rpy="0 0 0"/>
        <mass value="${m_B3}"/>
        <inertia ixx="${I_B3_XX}" ixy="0" ixz="0" iyy="${I_B3_YY}" iyz="0" izz="${I_B3_YY}"/>
      </inertial>
      <xacro:bar_visual length="${l_B3}" radius="0.01" rgba="0.15 0.6 0.3 1"/>
    </link>

    <!-- joint 2: B2 (vertical, on the actuator axis) on the M4 carriage; B1 and m2 ride the carriage -->
    <joint name="leg${k}_joint2" type="revolute">
      <parent link="carriage"/>
      <child link="leg${k}_B2"/>
      <origin xyz="${ex} ${ey} 0" rpy="0 0 ${beta_off}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-pi}" upper="${pi}" effort="0" velocity="10"/>
    </joint>
    <link name="leg${k}_B2">
      <inertial>
        <!-- I_B2 about the vertical (the bar's own axis); the transverse value is never excited -->
        <origin xyz="0 0 ${-l_B2/2}" rpy="0 0 0"/>
        <mass value="${m_B2}"/>
        <inertia ixx="${m_B2*l_B2**2/12}" ixy="0" ixz="0" iyy="${m_B2*l_B2**2/12}" iyz="0" izz="${I_B2}"/>
      </inertial>
      <visual>
        <origin xyz="0 0 ${-l_B2/2}" rpy="0 0 0"/>
        <geometry><cylinder radius="0.012" length="${l_B2}"/></geometry>
        <material name="column"><color rgba="0.55 0.55 0.6 1"/></material>
      </visual>
    </link>
    <xacro:point_link name="leg${k}_m3" parent="leg${k}_B2" xyz="0 0 ${-l_B2}" mass="${m3}"/>
    <xacro:point_link name="leg${k}_m2" parent="carriage" xyz="${ex} ${ey} 0" mass="${m2}"/>
    <xacro:point_link name="leg${k}_B1" parent="carriage" xyz="${ex} ${ey} 0" mass="${m_B1}"
                      rgba="0.55 0.55 0.6 1" radius="0.02"/>

    <!-- closure at joint 4: point of B3 (its end) ≡ point of B4 at l_B4/k from 9 -->
    <xacro:point_link name="closedloop${cl}_A" parent="leg${k}_B3" xyz="${l_B3} 0 0" mass="0"/>
    <xacro:point_link name="closedloop${cl}_B" parent="leg${k}_B4" xyz="${l_B4/k_mag} 0 0" mass="0"/>
    <!-- closure at joint 3: hinge about n_k = (0, -1, 0), two points on its axis; A on B2, so
         the rows are (r, −n_k, h) of the leg plane -->
    <xacro:point_link name="closedloop${cl+1}_A" parent="leg${k}_B2" xyz="0 0 ${-l_B2}" mass="0"/>
    <xacro:point_link name="closedloop${cl+1}_B" parent="leg${k}_B3" xyz="${l_B3/k_mag} 0 0" mass="0"/>
    <xacro:point_link name="closedloop${cl+2}_A" parent="leg${k}_B2" xyz="0 ${-hinge} ${-l_B2}" mass="0"/>
    <xacro:point_link name="closedloop${cl+2}_B" parent="leg${k}_B3" xyz="${l_B3/k_mag} ${-hinge} 0" mass="0"/>
  </xacro:macro>

  <!-- counterweight of a leg (docs/balancing.md), a body of its own fixed to B3 or B8 -->
  <xacro:macro name="counterweight" params="k location mass d">
    <xacro:if value="${location == 'joint7'}">
      <xacro:point_link name="leg${k}_counterweight" parent="leg${k}_B3" xyz="0 0 0" mass="${mass}"
                        rgba="0.8 0.1 0.1 1" radius="0.03"/>
    </xacro:if>
    <xacro:if value="${location == 'B3'}">
      <xacro:point_link name="leg${k}_counterweight" parent="leg${k}_B3" xyz="${-d} 0 0" mass="${mass}"
                        rgba="0.8 0.1 0.1 1" radius="0.03"/>
    </xacro:if>
    <xacro:if value="${location == 'B8'}">
      <xacro:point_link name="leg${k}_counterweight" parent="leg${k}_B8" xyz="${-d} 0 0" mass="${mass}"
                        rgba="0.8 0.1 0.1 1" radius="0.03"/>
    </xacro:if>
  </xacro:macro>
</robot>
