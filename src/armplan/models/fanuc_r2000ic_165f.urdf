<?xml version="1.0"?>
<!-- FANUC R-2000iC/165F for armplan: the chain, inertials and envelope capsules of
     armplan/models/fanuc_r2000ic_165f.json written as a URDF (SI: m, rad, kg). Joint values are URDF
     convention (j3 = J2 + J3 of the FANUC convention); joint 3 has the official FANUC URDF limits
     (-79..+180 deg, the JSON model's coupled J2+J3 limit); the FANUC J3 range (-132..+180 deg) is not
     expressible in URDF. Capsules use the <capsule radius length> extension (z axis of the origin).
     Sources: see the JSON model. Generated once from the JSON model; tests check both give the same FK. -->
<robot name="fanuc_r2000ic_165f">
  <link name="base_link">
    <inertial>
      <origin xyz="-0.104 -0.00417 0.135" rpy="0 0 0"/>
      <mass value="201"/>
      <inertia ixx="6.34" ixy="0.076" ixz="-0.138" iyy="12.3" iyz="0.00678" izz="15.7"/>
    </inertial>
    <collision>
      <origin xyz="-0.0734 -0.0042 0.0789" rpy="0 1.6952914617317587 -0.015017644390317823"/>
      <geometry><capsule radius="0.3245" length="0.6442583332794385"/></geometry>
    </collision>
  </link>
  <link name="fanuc_world"/>
  <joint name="base_link-fanuc_world" type="fixed">
    <parent link="base_link"/>
    <child link="fanuc_world"/>
    <origin xyz="0 0 0.67" rpy="0 0 0"/>
  </joint>
  <link name="J1_link">
    <inertial>
      <origin xyz="0.0206 0.0683 -0.123" rpy="0 0 0"/>
      <mass value="381"/>
      <inertia ixx="19.7" ixy="3.79" ixz="-1.49" iyy="27.5" iyz="-0.516" izz="32.1"/>
    </inertial>
    <collision>
      <origin xyz="0.0249 0.06975 -0.13635" rpy="0 1.5014371400847395 -0.07241649885443617"/>
      <geometry><capsule radius="0.4389" length="0.3477453378551609"/></geometry>
    </collision>
  </link>
  <joint name="J1" type="revolute">
    <parent link="base_link"/>
    <child link="J1_link"/>
    <origin xyz="0 0 0.67" rpy="0 0 0"/>
    <axis xyz="0 0 1.0"/>
    <limit lower="-3.228859116" upper="3.228859116" velocity="2.268928" effort="0"/>
  </joint>
  <link name="J2_link">
    <inertial>
      <origin xyz="-0.00183 0.229 0.441" rpy="0 0 0"/>
      <mass value="211"/>
      <inertia ixx="27.6" ixy="0.107" ixz="-0.763" iyy="28.4" iyz="-2.1" izz="4.04"/>
    </inertial>
    <collision>
      <origin xyz="0.0159 0.19985 0.04355" rpy="0 0.6534770890294544 0.006766814007718293"/>
      <geometry><capsule radius="0.2305" length="0.21877271310654808"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.04815 0.2223 0.4591" rpy="0 0.15082635221555662 1.6056983490237922"/>
      <geometry><capsule radius="0.219" length="0.47681313950016097"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.01945 0.2668 1.00815" rpy="0 0.4910511793261171 2.5215297695827874"/>
      <geometry><capsule radius="0.1793" length="0.13211048406542159"/></geometry>
    </collision>
  </link>
  <joint name="J2" type="revolute">
    <parent link="J1_link"/>
    <child link="J2_link"/>
    <origin xyz="0.312 0 0" rpy="0 0 0"/>
    <axis xyz="0 1.0 0"/>
    <limit lower="-1.047197551" upper="1.326450232" velocity="2.007129" effort="0"/>
  </joint>
  <link name="J3_link">
    <inertial>
      <origin xyz="0.324 0.055 0.127" rpy="0 0 0"/>
      <mass value="267"/>
      <inertia ixx="8.35" ixy="1.22" ixz="-3.34" iyy="26" iyz="0.436" izz="26.4"/>
    </inertial>
    <collision>
      <origin xyz="0.09715 0.06355 0.10475" rpy="0 1.8107368672415916 1.5787278261204427"/>
      <geometry><capsule radius="0.2998" length="0.16873917743073183"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.64365 -0.0002 0.23225" rpy="0 1.5717258663059661 0.001487264194358252"/>
      <geometry><capsule radius="0.0847" length="0.5379008272906819"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.99405 5e-05 0.22505" rpy="0 1.2645189576252558 1.8925468811915058"/>
      <geometry><capsule radius="0.1141" length="0.0003316624790355334"/></geometry>
    </collision>
  </link>
  <joint name="J3" type="revolute">
    <parent link="J2_link"/>
    <child link="J3_link"/>
    <origin xyz="0 0 1.075" rpy="0 0 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-1.37881" upper="3.141593" velocity="2.181662" effort="0"/>
  </joint>
  <link name="J4_link">
    <inertial>
      <origin xyz="1.18 -0.00867 0" rpy="0 0 0"/>
      <mass value="10.5"/>
      <inertia ixx="0.0412" ixy="0.00554" ixz="0" iyy="0.0947" iyz="0" izz="0.0925"/>
    </inertial>
    <collision>
      <origin xyz="1.1691 -0.0187 0.0001" rpy="0 1.5668183902281736 2.9545341548317503"/>
      <geometry><capsule radius="0.1077" length="0.20110982074478612"/></geometry>
    </collision>
  </link>
  <joint name="J4" type="revolute">
    <parent link="J3_link"/>
    <child link="J4_link"/>
    <origin xyz="0 0 0.225" rpy="0 0 0"/>
    <axis xyz="-1.0 0 0"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="3.141593" effort="0"/>
  </joint>
  <link name="J5_link">
    <inertial>
      <origin xyz="0.0485 -0.0214 0" rpy="0 0 0"/>
      <mass value="19.1"/>
      <inertia ixx="0.142" ixy="-0.0218" ixz="0" iyy="0.169" iyz="0" izz="0.209"/>
    </inertial>
    <collision>
      <origin xyz="0.04535 -0.01875 0.0003" rpy="0 1.5573371178720266 0.9995936360155823"/>
      <geometry><capsule radius="0.1669" length="0.044580489005842"/></geometry>
    </collision>
  </link>
  <joint name="J5" type="revolute">
    <parent link="J4_link"/>
    <child link="J5_link"/>
    <origin xyz="1.28 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1.0 0"/>
    <limit lower="-2.181661565" upper="2.181661565" velocity="3.141593" effort="0"/>
  </joint>
  <link name="J6_link">
    <inertial>
      <origin xyz="0.198 0 0" rpy="0 0 0"/>
      <mass value="0.982"/>
      <inertia ixx="0.00275" ixy="0" ixz="0" iyy="0.00148" iyz="0" izz="0.00148"/>
    </inertial>
    <collision>
      <origin xyz="0.20975 -5e-05 -0.0006" rpy="0 0.1563918719762838 1.629552149510613"/>
      <geometry><capsule radius="0.0801" length="0.010933434958877289"/></geometry>
    </collision>
  </link>
  <joint name="J6" type="revolute">
    <parent link="J5_link"/>
    <child link="J6_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1.0 0 0"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="4.537856" effort="0"/>
  </joint>
  <link name="flange"/>
  <joint name="J6-flange" type="fixed">
    <parent link="J6_link"/>
    <child link="flange"/>
    <origin xyz="0.215 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="3.14159265359 -1.570796326795 0"/>
  </joint>
</robot>
