<?xml version="1.0"?>
<!-- wuji hand (right), written by hug from hug_grasp.robots.tables; frame: conventions.md section 7 -->
<robot name="wuji_right">
  <link name="palm">
    <inertial><mass value="0.3"/><origin xyz="0 0 0"/><inertia ixx="3e-05" iyy="3e-05" izz="3e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.00101005 -0.002283555 0.0459585"/><geometry><box size="0.0368999 0.08143511 0.109917"/></geometry></collision>
  </link>
  <link name="finger1_link1">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.00237745 -0.00290955 0.007066" rpy="0 0.488725351 -2.25588916"/><geometry><cylinder radius="0.009" length="0.0160057622"/></geometry></collision>
  </link>
  <link name="finger1_link2">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.0001333525 0.0004957508 0.01733281" rpy="0 0.0296099057 1.83356747"/><geometry><cylinder radius="0.009" length="0.034680822"/></geometry></collision>
  </link>
  <link name="finger1_link3">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0.0001 0.01475" rpy="0 0.00677955715 1.57079633"/><geometry><cylinder radius="0.009" length="0.029500678"/></geometry></collision>
  </link>
  <link name="finger1_link4">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.000525 -0.0001 0.01565" rpy="0 0.0341361886 -2.95337115"/><geometry><cylinder radius="0.009" length="0.0313182455"/></geometry></collision>
  </link>
  <link name="thumb_tip">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="5.000000000000001e-07" iyy="5.000000000000001e-07" izz="5.000000000000001e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.009"/></geometry></collision>
  </link>
  <link name="finger2_link1">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0011 0 0.002" rpy="0 0.502843211 0"/><geometry><cylinder radius="0.009" length="0.00456508488"/></geometry></collision>
  </link>
  <link name="finger2_link2">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0.002375 0.021808845" rpy="0 0.108473308 1.57079633"/><geometry><cylinder radius="0.009" length="0.043875567"/></geometry></collision>
  </link>
  <link name="finger2_link3">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 -0.0001 0.01475" rpy="0 0.00677955715 -1.57079633"/><geometry><cylinder radius="0.009" length="0.029500678"/></geometry></collision>
  </link>
  <link name="finger2_link4">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.000525 0.0001 0.01335" rpy="0 0.0400115153 2.95337115"/><geometry><cylinder radius="0.009" length="0.0267213866"/></geometry></collision>
  </link>
  <link name="index_tip">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="5.000000000000001e-07" iyy="5.000000000000001e-07" izz="5.000000000000001e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.009"/></geometry></collision>
  </link>
  <link name="finger3_link1">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0011 0 0.002" rpy="0 0.502843211 0"/><geometry><cylinder radius="0.009" length="0.00456508488"/></geometry></collision>
  </link>
  <link name="finger3_link2">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0.002375 0.021808845" rpy="0 0.108473308 1.57079633"/><geometry><cylinder radius="0.009" length="0.043875567"/></geometry></collision>
  </link>
  <link name="finger3_link3">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 -0.0001 0.01475" rpy="0 0.00677955715 -1.57079633"/><geometry><cylinder radius="0.009" length="0.029500678"/></geometry></collision>
  </link>
  <link name="finger3_link4">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.0005245435 0.00010051975 0.01335" rpy="0 0.0399852762 2.95225525"/><geometry><cylinder radius="0.009" length="0.0267213585"/></geometry></collision>
  </link>
  <link name="middle_tip">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="5.000000000000001e-07" iyy="5.000000000000001e-07" izz="5.000000000000001e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.009"/></geometry></collision>
  </link>
  <link name="finger4_link1">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0011 0 0.002" rpy="0 0.502843211 0"/><geometry><cylinder radius="0.009" length="0.00456508488"/></geometry></collision>
  </link>
  <link name="finger4_link2">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0.002375 0.021808845" rpy="0 0.108473308 1.57079633"/><geometry><cylinder radius="0.009" length="0.043875567"/></geometry></collision>
  </link>
  <link name="finger4_link3">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 -0.0001 0.01475" rpy="0 0.00677955715 -1.57079633"/><geometry><cylinder radius="0.009" length="0.029500678"/></geometry></collision>
  </link>
  <link name="finger4_link4">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.000529805 9.52254e-05 0.01335" rpy="0 0.0402998716 2.96375477"/><geometry><cylinder radius="0.009" length="0.0267216961"/></geometry></collision>
  </link>
  <link name="ring_tip">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="5.000000000000001e-07" iyy="5.000000000000001e-07" izz="5.000000000000001e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.009"/></geometry></collision>
  </link>
  <link name="finger5_link1">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0011 0 0.002" rpy="0 0.502843211 0"/><geometry><cylinder radius="0.009" length="0.00456508488"/></geometry></collision>
  </link>
  <link name="finger5_link2">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0.002375 0.021808845" rpy="0 0.108473308 1.57079633"/><geometry><cylinder radius="0.009" length="0.043875567"/></geometry></collision>
  </link>
  <link name="finger5_link3">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 -0.0001 0.01475" rpy="0 0.00677955715 -1.57079633"/><geometry><cylinder radius="0.009" length="0.029500678"/></geometry></collision>
  </link>
  <link name="finger5_link4">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.0005223195 0.00010565475 0.01335" rpy="0 0.0398962935 2.94200582"/><geometry><cylinder radius="0.009" length="0.0267212635"/></geometry></collision>
  </link>
  <link name="pinky_tip">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="5.000000000000001e-07" iyy="5.000000000000001e-07" izz="5.000000000000001e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.009"/></geometry></collision>
  </link>
  <joint name="finger1_joint1" type="revolute">
    <parent link="palm"/>
    <child link="finger1_link1"/>
    <origin xyz="0.0084399 0.020587 0.028893" rpy="-1.328 -0.37161 -0.7307"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0475" upper="1.6033" effort="0.4452" velocity="10"/>
  </joint>
  <joint name="finger1_joint2" type="revolute">
    <parent link="finger1_link1"/>
    <child link="finger1_link2"/>
    <origin xyz="-0.0047549 -0.0058191 0.014132" rpy="0.57428 0.23677 -1.3382"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1387" upper="0.9324" effort="0.4259" velocity="10"/>
  </joint>
  <joint name="finger1_joint3" type="revolute">
    <parent link="finger1_link2"/>
    <child link="finger1_link3"/>
    <origin xyz="-0.000266705 0.0009915016 0.03466562" rpy="0.04904945 0.01731124 1.233052"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4642" upper="1.5623" effort="0.1888" velocity="10"/>
  </joint>
  <joint name="finger1_joint4" type="revolute">
    <parent link="finger1_link3"/>
    <child link="finger1_link4"/>
    <origin xyz="0 0.0002 0.0295" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4699" upper="1.5568" effort="0.1468" velocity="10"/>
  </joint>
  <joint name="finger1_tip_joint" type="fixed">
    <parent link="finger1_link4"/>
    <child link="thumb_tip"/>
    <origin xyz="-0.00105 -0.0002 0.0313" rpy="0 0 0"/>
  </joint>
  <joint name="finger2_joint1" type="revolute">
    <parent link="palm"/>
    <child link="finger2_link1"/>
    <origin xyz="-0.0058701 0.029434 0.091917" rpy="-0.11071 -0.071139 -0.21822"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1585" upper="1.5604" effort="0.6188" velocity="10"/>
  </joint>
  <joint name="finger2_joint2" type="revolute">
    <parent link="finger2_link1"/>
    <child link="finger2_link2"/>
    <origin xyz="0.0022 0 0.004" rpy="0 0 1.570796"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.37" upper="0.37" effort="0.1822" velocity="10"/>
  </joint>
  <joint name="finger2_joint3" type="revolute">
    <parent link="finger2_link2"/>
    <child link="finger2_link3"/>
    <origin xyz="0 0.00475 0.04361769" rpy="0 0 -1.571065"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4777" upper="1.5485" effort="0.2251" velocity="10"/>
  </joint>
  <joint name="finger2_joint4" type="revolute">
    <parent link="finger2_link3"/>
    <child link="finger2_link4"/>
    <origin xyz="0 -0.0002 0.0295" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4683" upper="1.5753" effort="0.217" velocity="10"/>
  </joint>
  <joint name="finger2_tip_joint" type="fixed">
    <parent link="finger2_link4"/>
    <child link="index_tip"/>
    <origin xyz="-0.00105 0.0002 0.0267" rpy="0 0 0"/>
  </joint>
  <joint name="finger3_joint1" type="revolute">
    <parent link="palm"/>
    <child link="finger3_link1"/>
    <origin xyz="-0.01046 0.0074615 0.089544" rpy="-5.0886e-05 -0.087266 0.00058387"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1644" upper="1.5516" effort="0.6494" velocity="10"/>
  </joint>
  <joint name="finger3_joint2" type="revolute">
    <parent link="finger3_link1"/>
    <child link="finger3_link2"/>
    <origin xyz="0.0022 0 0.004" rpy="0 0 1.570796"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.37" upper="0.37" effort="0.1827" velocity="10"/>
  </joint>
  <joint name="finger3_joint3" type="revolute">
    <parent link="finger3_link2"/>
    <child link="finger3_link3"/>
    <origin xyz="0 0.00475 0.04361769" rpy="0 0 -1.571065"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4739" upper="1.5512" effort="0.2078" velocity="10"/>
  </joint>
  <joint name="finger3_joint4" type="revolute">
    <parent link="finger3_link3"/>
    <child link="finger3_link4"/>
    <origin xyz="0 -0.0002 0.0295" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4684" upper="1.5745" effort="0.2018" velocity="10"/>
  </joint>
  <joint name="finger3_tip_joint" type="fixed">
    <parent link="finger3_link4"/>
    <child link="middle_tip"/>
    <origin xyz="-0.001049087 0.0002010395 0.0267" rpy="0 0 0"/>
  </joint>
  <joint name="finger4_joint1" type="revolute">
    <parent link="palm"/>
    <child link="finger4_link1"/>
    <origin xyz="-0.0076649 -0.013712 0.084429" rpy="0.090375 -0.083436 0.047127"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1554" upper="1.5585" effort="0.6389" velocity="10"/>
  </joint>
  <joint name="finger4_joint2" type="revolute">
    <parent link="finger4_link1"/>
    <child link="finger4_link2"/>
    <origin xyz="0.0022 0 0.004" rpy="0 0 1.570796"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.37" upper="0.37" effort="0.1832" velocity="10"/>
  </joint>
  <joint name="finger4_joint3" type="revolute">
    <parent link="finger4_link2"/>
    <child link="finger4_link3"/>
    <origin xyz="0 0.00475 0.04361769" rpy="0 0 -1.571065"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4765" upper="1.5487" effort="0.2249" velocity="10"/>
  </joint>
  <joint name="finger4_joint4" type="revolute">
    <parent link="finger4_link3"/>
    <child link="finger4_link4"/>
    <origin xyz="0 -0.0002 0.0295" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4777" upper="1.5634" effort="0.2044" velocity="10"/>
  </joint>
  <joint name="finger4_tip_joint" type="fixed">
    <parent link="finger4_link4"/>
    <child link="ring_tip"/>
    <origin xyz="-0.00105961 0.0001904508 0.0267" rpy="0 0 0"/>
  </joint>
  <joint name="finger5_joint1" type="revolute">
    <parent link="palm"/>
    <child link="finger5_link1"/>
    <origin xyz="-0.002268651 -0.03400111 0.07428134" rpy="0.1924837 -0.09251723 0.1576728"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1626" upper="1.5585" effort="0.6441" velocity="10"/>
  </joint>
  <joint name="finger5_joint2" type="revolute">
    <parent link="finger5_link1"/>
    <child link="finger5_link2"/>
    <origin xyz="0.0022 0 0.004" rpy="0 0 1.570796"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.37" upper="0.37" effort="0.1798" velocity="10"/>
  </joint>
  <joint name="finger5_joint3" type="revolute">
    <parent link="finger5_link2"/>
    <child link="finger5_link3"/>
    <origin xyz="0 0.00475 0.04361769" rpy="0 0 -1.571065"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4768" upper="1.549" effort="0.2384" velocity="10"/>
  </joint>
  <joint name="finger5_joint4" type="revolute">
    <parent link="finger5_link3"/>
    <child link="finger5_link4"/>
    <origin xyz="0 -0.0002 0.0295" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.4683" upper="1.5735" effort="0.1866" velocity="10"/>
  </joint>
  <joint name="finger5_tip_joint" type="fixed">
    <parent link="finger5_link4"/>
    <child link="pinky_tip"/>
    <origin xyz="-0.001044639 0.0002113095 0.0267" rpy="0 0 0"/>
  </joint>
</robot>
