<?xml version="1.0"?>
<!--
  lwr4_spatula.urdf: a KUKA LWR4 / LBR 4+ type 7-DOF arm holding a spatula, for symbolink's
  kinematic simulation. Written for this project from published kinematic figures; no meshes.

  Kinematic figures (KUKA LBR 4+ / LWR4+ specification, the figures used by the common ROS
  descriptions of the arm):
    base plate -> shoulder (axis A2)   0.3105 m  (= 0.1100 to A1's bearing + 0.2005)
    shoulder (A2) -> elbow (A4)        0.4000 m  (A3 at 0.2000 between them)
    elbow (A4) -> wrist (A6)           0.3900 m  (A5 at 0.2000 between them)
    wrist (A6) -> flange               0.0780 m  (A7's axis passes through the wrist point)
  Axis directions in this model: A1 z, A2 y, A3 z, A4 -y, A5 z, A6 y, A7 z (all axes meet the
  arm's centre line; the zero configuration is the arm stretched straight up along base z).
  Position limits: +-170, +-120, +-170, +-120, +-170, +-120, +-170 deg.
  Velocity limits (LBR 4+ datasheet): 110, 110, 128, 128, 204, 184, 184 deg/s.
  Torque limits: 176, 176, 100, 100, 100, 38, 38 N m (datasheet order of magnitude; not used by
  the kinematic controller).
  Masses and inertias are plausible values (about 16 kg in total, links modelled as solid
  cylinders of radius 0.06 m); the controller is kinematic and does not use them.

  Tool: a straight spatula held in the hand. Fixed frames:
    lwr_flange     the mounting flange (z out of the flange)
    spatula        the handle grip, 0.08 m out of the flange along its z axis;
                   x along the handle pointing to the blade (handle -> tip), z normal to the
                   blade's flat face (= flange x), y = z cross x (= -flange y)
    spatula.blade  the blade centre, 0.25 m further along x, same orientation as `spatula`
  With this convention roll = yaw = 0 of the virtual linkage means the blade lies horizontal.

  Collision geometry (<collision>, read by Pinocchio's GeometryModel and checked with coal): the
  links' cylinders as drawn, a sphere at the wrist, the hand as a cylinder around the handle's
  end, the handle (radius 0.012 m) and the blade as a 0.10 x 0.08 x 0.003 m box (the ontology's
  spatula.blade: 3 mm thick).
-->
<robot name="lwr4_spatula">
  <link name="lwr_base_link">
    <inertial>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0023" ixy="0" ixz="0" iyy="0.0023" iyz="0" izz="0.0036"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.11"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.11"/></geometry>
    </collision>
  </link>

  <joint name="lwr_a1" type="revolute">
    <parent link="lwr_base_link"/>
    <child link="lwr_link_1"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597284" upper="2.9670597284" velocity="1.9198621772" effort="176"/>
  </joint>
  <link name="lwr_link_1">
    <inertial>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <mass value="2.35"/>
      <inertia ixx="0.0100" ixy="0" ixz="0" iyy="0.0100" iyz="0" izz="0.0042"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2005"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2005"/></geometry>
    </collision>
  </link>

  <joint name="lwr_a2" type="revolute">
    <parent link="lwr_link_1"/>
    <child link="lwr_link_2"/>
    <origin xyz="0 0 0.2005" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951024" upper="2.0943951024" velocity="1.9198621772" effort="176"/>
  </joint>
  <link name="lwr_link_2">
    <inertial>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <mass value="2.35"/>
      <inertia ixx="0.0100" ixy="0" ixz="0" iyy="0.0100" iyz="0" izz="0.0042"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.20"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.20"/></geometry>
    </collision>
  </link>

  <joint name="lwr_a3" type="revolute">
    <parent link="lwr_link_2"/>
    <child link="lwr_link_3"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597284" upper="2.9670597284" velocity="2.2340214426" effort="100"/>
  </joint>
  <link name="lwr_link_3">
    <inertial>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <mass value="2.35"/>
      <inertia ixx="0.0100" ixy="0" ixz="0" iyy="0.0100" iyz="0" izz="0.0042"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.20"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.20"/></geometry>
    </collision>
  </link>

  <joint name="lwr_a4" type="revolute">
    <parent link="lwr_link_3"/>
    <child link="lwr_link_4"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951024" upper="2.0943951024" velocity="2.2340214426" effort="100"/>
  </joint>
  <link name="lwr_link_4">
    <inertial>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <mass value="2.35"/>
      <inertia ixx="0.0100" ixy="0" ixz="0" iyy="0.0100" iyz="0" izz="0.0042"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.20"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.10" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.20"/></geometry>
    </collision>
  </link>

  <joint name="lwr_a5" type="revolute">
    <parent link="lwr_link_4"/>
    <child link="lwr_link_5"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597284" upper="2.9670597284" velocity="3.5604716740" effort="100"/>
  </joint>
  <link name="lwr_link_5">
    <inertial>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <mass value="2.35"/>
      <inertia ixx="0.0092" ixy="0" ixz="0" iyy="0.0092" iyz="0" izz="0.0042"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.19"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.19"/></geometry>
    </collision>
  </link>

  <joint name="lwr_a6" type="revolute">
    <parent link="lwr_link_5"/>
    <child link="lwr_link_6"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951024" upper="2.0943951024" velocity="3.2114058236" effort="38"/>
  </joint>
  <link name="lwr_link_6">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.06"/></geometry>
    </visual>
    <collision>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>

  <joint name="lwr_a7" type="revolute">
    <parent link="lwr_link_6"/>
    <child link="lwr_link_7"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597284" upper="2.9670597284" velocity="3.2114058236" effort="38"/>
  </joint>
  <link name="lwr_link_7">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00015" ixy="0" ixz="0" iyy="0.00015" iyz="0" izz="0.00020"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.039" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.078"/></geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.039" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.078"/></geometry>
    </collision>
  </link>

  <joint name="lwr_flange_joint" type="fixed">
    <parent link="lwr_link_7"/>
    <child link="lwr_flange"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
  </joint>
  <link name="lwr_flange">
    <!-- the hand closed around the handle (collision only): 0.10 m out of the flange -->
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.10"/></geometry>
    </collision>
  </link>

  <!-- the hand closed around the handle: grip 0.08 m out of the flange; spatula x = flange z,
       spatula z = flange x (rpy below is that rotation) -->
  <joint name="spatula_grip_joint" type="fixed">
    <parent link="lwr_flange"/>
    <child link="spatula"/>
    <origin xyz="0 0 0.08" rpy="3.14159265358979 -1.57079632679490 0"/>
  </joint>
  <link name="spatula">
    <inertial>
      <origin xyz="0.12 0 0" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.00002" ixy="0" ixz="0" iyy="0.0012" iyz="0" izz="0.0012"/>
    </inertial>
    <!-- A kitchen turner's offset handle: it rises 30 degrees out of the blade's plane, its near
         end 25 mm above the blade's rear edge (the thin neck joining them is not modelled), so
         the blade can lie flat on a surface and slide under a pancake without the handle
         entering either. Its far end is 0.25 m behind the blade's centre along the tilted
         handle: centre (0.25 - 0.25 cos 30 + 0.10 cos 30, 0, 0.25 sin 30 - 0.10 sin 30);
         axis rotated 120 deg about y. -->
    <visual>
      <origin xyz="0.12010 0 0.075" rpy="0 2.09439510239320 0"/>
      <geometry><cylinder radius="0.012" length="0.20"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.12010 0 0.075" rpy="0 2.09439510239320 0"/>
      <geometry><cylinder radius="0.012" length="0.20"/></geometry>
    </collision>
  </link>

  <joint name="spatula_blade_joint" type="fixed">
    <parent link="spatula"/>
    <child link="spatula.blade"/>
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
  </joint>
  <link name="spatula.blade">
    <visual>
      <geometry><box size="0.10 0.08 0.003"/></geometry>
    </visual>
    <collision>
      <geometry><box size="0.10 0.08 0.003"/></geometry>
    </collision>
  </link>
</robot>
