<?xml version="1.0"?>
<!-- ability hand (right), written by hug from hug_grasp.robots.tables; frame: conventions.md section 7 -->
<robot name="ability_right">
  <link name="palm">
    <inertial><mass value="0.3"/><origin xyz="0 0 0"/><inertia ixx="3e-05" iyy="3e-05" izz="3e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.016 0.016 0.016"/></geometry></collision>
  </link>
  <link name="hand_base">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.0120238332 0.00189062373 0.0161648246" rpy="0 0.645396762 2.98562996"/><geometry><cylinder radius="0.008" length="0.0404696716"/></geometry></collision>
  </link>
  <link name="finger_base">
    <inertial><mass value="0.3"/><origin xyz="0 0 0"/><inertia ixx="3e-05" iyy="3e-05" izz="3e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="-0.0200156465 -0.0076551355 -0.0339269745"/><geometry><box size="0.075011293 0.031310271 0.083853949"/></geometry></collision>
  </link>
  <link name="thumb_L1">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.013914175 0 0.00737535" rpy="0 1.08339077 0"/><geometry><cylinder radius="0.008" length="0.031496035"/></geometry></collision>
  </link>
  <link name="thumb_L2">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0325 0.008 0" rpy="0 1.57079633 0.241355491"/><geometry><cylinder radius="0.008" length="0.0669402719"/></geometry></collision>
  </link>
  <link name="thumb_tip">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="5.000000000000001e-07" iyy="5.000000000000001e-07" izz="5.000000000000001e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="index_L1">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0192363615 0.0016288475 0" rpy="0 1.57079633 0.0844739403"/><geometry><cylinder radius="0.008" length="0.0386104"/></geometry></collision>
  </link>
  <link name="index_L2">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0175 -0.009 0" rpy="0 1.57079633 -0.475010756"/><geometry><cylinder radius="0.008" length="0.0393573373"/></geometry></collision>
  </link>
  <link name="index_tip">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="5.000000000000001e-07" iyy="5.000000000000001e-07" izz="5.000000000000001e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="middle_L1">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0192363615 0.0016288475 0" rpy="0 1.57079633 0.0844739403"/><geometry><cylinder radius="0.008" length="0.0386104"/></geometry></collision>
  </link>
  <link name="middle_L2">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0175 -0.009 0" rpy="0 1.57079633 -0.475010756"/><geometry><cylinder radius="0.008" length="0.0393573373"/></geometry></collision>
  </link>
  <link name="middle_tip">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="5.000000000000001e-07" iyy="5.000000000000001e-07" izz="5.000000000000001e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="ring_L1">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0192363615 0.0016288475 0" rpy="0 1.57079633 0.0844739403"/><geometry><cylinder radius="0.008" length="0.0386104"/></geometry></collision>
  </link>
  <link name="ring_L2">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0175 -0.009 0" rpy="0 1.57079633 -0.475010756"/><geometry><cylinder radius="0.008" length="0.0393573373"/></geometry></collision>
  </link>
  <link name="ring_tip">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="5.000000000000001e-07" iyy="5.000000000000001e-07" izz="5.000000000000001e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <link name="pinky_L1">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0192363615 0.0016288475 0" rpy="0 1.57079633 0.0844739403"/><geometry><cylinder radius="0.008" length="0.0386104"/></geometry></collision>
  </link>
  <link name="pinky_L2">
    <inertial><mass value="0.02"/><origin xyz="0 0 0"/><inertia ixx="2.0000000000000003e-06" iyy="2.0000000000000003e-06" izz="2.0000000000000003e-06" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.0175 -0.009 0" rpy="0 1.57079633 -0.475010756"/><geometry><cylinder radius="0.008" length="0.0393573373"/></geometry></collision>
  </link>
  <link name="pinky_tip">
    <inertial><mass value="0.005"/><origin xyz="0 0 0"/><inertia ixx="5.000000000000001e-07" iyy="5.000000000000001e-07" izz="5.000000000000001e-07" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius="0.008"/></geometry></collision>
  </link>
  <joint name="palm_to_base" type="fixed">
    <parent link="palm"/>
    <child link="hand_base"/>
    <origin xyz="0 0 0" rpy="0 0 -1.57079"/>
  </joint>
  <joint name="base_to_fingers" type="fixed">
    <parent link="hand_base"/>
    <child link="finger_base"/>
    <origin xyz="-0.0240476665 0.00378124745 0.0323296492" rpy="3.14148426 -0.08848813 -3.14036612"/>
  </joint>
  <joint name="thumb_q1" type="revolute">
    <parent link="finger_base"/>
    <child link="thumb_L1"/>
    <origin xyz="0 0 0" rpy="3.14159265 0 -0.188844346"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951" upper="0" effort="1.2" velocity="40.3389"/>
  </joint>
  <joint name="thumb_q2" type="revolute">
    <parent link="thumb_L1"/>
    <child link="thumb_L2"/>
    <origin xyz="0.0278283501 0 0.0147507" rpy="1.83259571 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.0943951" effort="6" velocity="8.06778"/>
  </joint>
  <joint name="thumb_tip_joint" type="fixed">
    <parent link="thumb_L2"/>
    <child link="thumb_tip"/>
    <origin xyz="0.065 0.016 0" rpy="0 0 0"/>
  </joint>
  <joint name="index_q1" type="revolute">
    <parent link="finger_base"/>
    <child link="index_L1"/>
    <origin xyz="0.00949 -0.01304 -0.06295" rpy="-1.15954265 1.284473 -1.05100165"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.0943951" effort="6" velocity="8.06778"/>
  </joint>
  <joint name="index_q2" type="revolute">
    <parent link="index_L1"/>
    <child link="index_L2"/>
    <origin xyz="0.038472723 0.003257695 0" rpy="0 0 0.084474"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.6586" effort="6" velocity="8.06778"/>
    <mimic joint="index_q1" multiplier="1.05851325" offset="0.72349796"/>
  </joint>
  <joint name="index_tip_joint" type="fixed">
    <parent link="index_L2"/>
    <child link="index_tip"/>
    <origin xyz="0.035 -0.018 0" rpy="0 0 0"/>
  </joint>
  <joint name="middle_q1" type="revolute">
    <parent link="finger_base"/>
    <child link="middle_L1"/>
    <origin xyz="-0.009653191 -0.015310271 -0.067853949" rpy="-1.28106165 1.308458 -1.24537565"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.0943951" effort="6" velocity="8.06778"/>
  </joint>
  <joint name="middle_q2" type="revolute">
    <parent link="middle_L1"/>
    <child link="middle_L2"/>
    <origin xyz="0.038472723 0.003257695 0" rpy="0 0 0.084474"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.6586" effort="6" velocity="8.06778"/>
    <mimic joint="middle_q1" multiplier="1.05851325" offset="0.72349796"/>
  </joint>
  <joint name="middle_tip_joint" type="fixed">
    <parent link="middle_L2"/>
    <child link="middle_tip"/>
    <origin xyz="0.035 -0.018 0" rpy="0 0 0"/>
  </joint>
  <joint name="ring_q1" type="revolute">
    <parent link="finger_base"/>
    <child link="ring_L1"/>
    <origin xyz="-0.02995426 -0.014212492 -0.067286105" rpy="-1.42499465 1.321452 -1.46573065"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.0943951" effort="6" velocity="8.06778"/>
  </joint>
  <joint name="ring_q2" type="revolute">
    <parent link="ring_L1"/>
    <child link="ring_L2"/>
    <origin xyz="0.038472723 0.003257695 0" rpy="0 0 0.084474"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.6586" effort="6" velocity="8.06778"/>
    <mimic joint="ring_q1" multiplier="1.05851325" offset="0.72349796"/>
  </joint>
  <joint name="ring_tip_joint" type="fixed">
    <parent link="ring_L2"/>
    <child link="ring_tip"/>
    <origin xyz="0.035 -0.018 0" rpy="0 0 0"/>
  </joint>
  <joint name="pinky_q1" type="revolute">
    <parent link="finger_base"/>
    <child link="pinky_L1"/>
    <origin xyz="-0.049521293 -0.011004583 -0.063029065" rpy="-1.37648265 1.32222 -1.48320965"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.0943951" effort="6" velocity="8.06778"/>
  </joint>
  <joint name="pinky_q2" type="revolute">
    <parent link="pinky_L1"/>
    <child link="pinky_L2"/>
    <origin xyz="0.038472723 0.003257695 0" rpy="0 0 0.084474"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.6586" effort="6" velocity="8.06778"/>
    <mimic joint="pinky_q1" multiplier="1.05851325" offset="0.72349796"/>
  </joint>
  <joint name="pinky_tip_joint" type="fixed">
    <parent link="pinky_L2"/>
    <child link="pinky_tip"/>
    <origin xyz="0.035 -0.018 0" rpy="0 0 0"/>
  </joint>
</robot>
