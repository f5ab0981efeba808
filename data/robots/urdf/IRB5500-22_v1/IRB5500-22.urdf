<?xml version="1.0" ?>
<robot name="IRB5500_22">

<link name="base_link">
  <inertial>
    <origin xyz="0.29563026796635283 0.24825514618313058 0.3073352992602315" rpy="0 0 0"/>
    <mass value="546.7722107426897"/>
    <inertia ixx="27.709277" iyy="24.796339" izz="29.08044" ixy="0.039619" iyz="-0.015266" ixz="-3.497012"/>
  </inertial>
  <visual>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/base_link.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </visual>
  <collision>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/base_link.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </collision>
</link>

<link name="link_1">
  <inertial>
    <origin xyz="2.644854479871839e-07 0.025223073018613457 0.34574472453644944" rpy="0 0 0"/>
    <mass value="1170.5411783269178"/>
    <inertia ixx="49.389645" iyy="64.386597" izz="51.895372" ixy="0.000256" iyz="1.243111" ixz="4.3e-05"/>
  </inertial>
  <visual>
    <origin xyz="-0.515249 -0.226004 -0.484024" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_1.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </visual>
  <collision>
    <origin xyz="-0.515249 -0.226004 -0.484024" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_1.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </collision>
</link>

<link name="link_2">
  <inertial>
    <origin xyz="1.2537374863064166e-05 -0.0647454747143845 0.6879393746685093" rpy="0 0 0"/>
    <mass value="723.6999417469983"/>
    <inertia ixx="160.035017" iyy="163.2317" izz="8.46551" ixy="-0.01496" iyz="2.579054" ixz="0.028195"/>
  </inertial>
  <visual>
    <origin xyz="-0.515249 0.005042 -0.92" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_2.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </visual>
  <collision>
    <origin xyz="-0.515249 0.005042 -0.92" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_2.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </collision>
</link>

<link name="link_3">
  <inertial>
    <origin xyz="0.39725233168241525 0.1434579842579379 -0.0005618457435807578" rpy="0 0 0"/>
    <mass value="607.3432707370075"/>
    <inertia ixx="6.245279" iyy="118.657628" izz="118.266171" ixy="-3.559113" iyz="0.043939" ixz="-0.002031"/>
  </inertial>
  <visual>
    <origin xyz="-0.515451 -0.030633 -2.220003" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_3.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </visual>
  <collision>
    <origin xyz="-0.515451 -0.030633 -2.220003" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_3.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </collision>
</link>

<link name="link_4">
  <inertial>
    <origin xyz="0.04504388184360586 0.015639941628475207 1.3726082359610814e-06" rpy="0 0 0"/>
    <mass value="13.246564877496244"/>
    <inertia ixx="0.043539" iyy="0.036823" izz="0.029169" ixy="-0.006373" iyz="1e-06" ixz="-1e-06"/>
  </inertial>
  <visual>
    <origin xyz="-1.956451 -0.247633 -2.219964" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_4.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </visual>
  <collision>
    <origin xyz="-1.956451 -0.247633 -2.219964" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_4.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </collision>
</link>

<link name="link_5">
  <inertial>
    <origin xyz="0.05993573448242451 -0.022501336628881152 -2.8488179162344807e-06" rpy="0 0 0"/>
    <mass value="22.90378370207612"/>
    <inertia ixx="0.078073" iyy="0.096705" izz="0.075709" ixy="0.0" iyz="2e-06" ixz="0.0"/>
  </inertial>
  <visual>
    <origin xyz="-2.030866 -0.244191 -2.219964" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_5.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </visual>
  <collision>
    <origin xyz="-2.030866 -0.244191 -2.219964" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_5.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </collision>
</link>

<link name="link_5b">
  <inertial>
    <origin xyz="0.027322789075515885 0.015066692567060225 1.2588592559481526e-06" rpy="0 0 0"/>
    <mass value="11.027488801145376"/>
    <inertia ixx="0.031527" iyy="0.028228" izz="0.022716" ixy="0.005894" iyz="1e-06" ixz="1e-06"/>
  </inertial>
  <visual>
    <origin xyz="-2.150738 -0.244191 -2.219964" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_5b.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </visual>
  <collision>
    <origin xyz="-2.150738 -0.244191 -2.219964" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_5b.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </collision>
</link>

<link name="link_6">
  <inertial>
    <origin xyz="-0.005525629166066803 1.09537246251179e-06 -9.113715573327852e-07" rpy="0 0 0"/>
    <mass value="0.3574993425525093"/>
    <inertia ixx="0.001069" iyy="0.000548" izz="0.000527" ixy="0.0" iyz="-5e-06" ixz="-0.0"/>
  </inertial>
  <visual>
    <origin xyz="-2.237551 -0.247633 -2.219964" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_6.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </visual>
  <collision>
    <origin xyz="-2.237551 -0.247633 -2.219964" rpy="0 0 0"/>
    <geometry>
      <mesh filename="meshes/link_6.stl" scale="0.001 0.001 0.001"/>
    </geometry>
  </collision>
</link>

<joint name="joint_1" type="continuous">
  <origin xyz="0.515249 0.226004 0.484024" rpy="0 0 0"/>
  <parent link="base_link"/>
  <child link="link_1"/>
  <axis xyz="-0.0 0.000105 -1.0"/>
</joint>

<joint name="joint_2" type="continuous">
  <origin xyz="0.0 -0.231046 0.435976" rpy="0 0 0"/>
  <parent link="link_1"/>
  <child link="link_2"/>
  <axis xyz="-0.0 -1.0 -0.000105"/>
</joint>

<joint name="joint_3" type="continuous">
  <origin xyz="0.000202 0.035675 1.300003" rpy="0 0 0"/>
  <parent link="link_2"/>
  <child link="link_3"/>
  <axis xyz="-0.0 1.0 0.000105"/>
</joint>

<joint name="joint_4" type="continuous">
  <origin xyz="1.441 0.217 -3.9e-05" rpy="0 0 0"/>
  <parent link="link_3"/>
  <child link="link_4"/>
  <axis xyz="1.0 -0.0 0.0"/>
</joint>

<joint name="joint_5" type="continuous">
  <origin xyz="0.074415 -0.003442 0.0" rpy="0 0 0"/>
  <parent link="link_4"/>
  <child link="link_5"/>
  <axis xyz="0.819152 -0.573576 -6e-05"/>
</joint>

<joint name="joint_6" type="continuous">
  <origin xyz="0.119872 0.0 0.0" rpy="0 0 0"/>
  <parent link="link_5"/>
  <child link="link_5b"/>
  <axis xyz="0.819152 0.573576 6e-05"/>
</joint>

<joint name="joint_6b" type="revolute">
  <origin xyz="0.086813 0.003442 0.0" rpy="0 0 0"/>
  <parent link="link_5b"/>
  <child link="link_6"/>
  <axis xyz="-1.0 0.0 -0.0"/>
  <limit upper="0.0" lower="0.0" effort="100" velocity="100"/>
</joint>

<link name="flange">
</link>

<link name="tool0">
</link>

<joint name="joint_6_flange" type="fixed">
  <origin xyz="0 0 0" rpy="0 1.57 0"/>
  <parent link="link_6"/>
  <child link="flange"/>
</joint>

<joint name="flange_tool0" type="fixed">
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <parent link="flange"/>
  <child link="tool0"/>
</joint>

</robot>