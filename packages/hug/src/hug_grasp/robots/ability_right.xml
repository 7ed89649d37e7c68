<mujoco model="ability_right">
  <compiler angle="radian"/>
  <default><geom contype="2" conaffinity="1" condim="4" friction="0.9 0.01 0.0001" solref="0.004 1" rgba="0.75 0.75 0.8 1"/></default>
  <worldbody>
    <body name="target" mocap="true"/>
    <body name="palm">
      <freejoint name="float"/>
      <geom type="box" pos="0 0 0" size="0.008 0.008 0.008" mass="0.3"/>
      <body name="hand_base" pos="0 0 0" quat="0.707109018 0 0 -0.707104544">
        <geom type="capsule" fromto="0 0 0 -0.0240476665 0.00378124745 0.0323296492" size="0.008" mass="0.02"/>
        <body name="finger_base" pos="-0.0240476665 0.00378124745 0.0323296492" quat="0.0442296563 0.000610269503 -0.999021203 -2.70191846e-05">
          <geom type="box" pos="-0.0200156465 -0.0076551355 -0.0339269745" size="0.0375056465 0.0156551355 0.0419269745" mass="0.05"/>
          <body name="thumb_L1" pos="0 0 0" quat="6.09595828e-17 0.995545538 -0.0942819315 -5.77310328e-18">
            <joint name="thumb_q1" axis="0 0 1" range="-2.0943951 0" damping="0.05" armature="0.001"/>
            <geom type="capsule" fromto="0 0 0 0.0278283501 0 0.0147507" size="0.008" mass="0.02"/>
            <body name="thumb_L2" pos="0.0278283501 0 0.0147507" quat="0.608761429 0.79335334 0 0">
              <joint name="thumb_q2" axis="0 0 1" range="0 2.0943951" damping="0.05" armature="0.001"/>
              <geom type="capsule" fromto="0 0 0 0.065 0.016 0" size="0.008" mass="0.02"/>
              <body name="thumb_tip" pos="0.065 0.016 0" quat="1 0 0 0">
                <geom name="thumb_tip" type="sphere" size="0.008" mass="0.005"/>
              </body>
            </body>
          </body>
          <body name="index_L1" pos="0.00949 -0.01304 -0.06295" quat="0.744129029 -0.128113408 0.653556109 -0.0521857791">
            <joint name="index_q1" axis="0 0 1" range="0 2.0943951" damping="0.05" armature="0.001"/>
            <geom type="capsule" fromto="0 0 0 0.038472723 0.003257695 0" size="0.008" mass="0.02"/>
            <body name="index_L2" pos="0.038472723 0.003257695 0" quat="0.999108151 0 0 0.0422244429">
              <joint name="index_q2" axis="0 0 1" range="0 2.6586" damping="0.05" armature="0.001"/>
              <geom type="capsule" fromto="0 0 0 0.035 -0.018 0" size="0.008" mass="0.02"/>
              <body name="index_tip" pos="0.035 -0.018 0" quat="1 0 0 0">
                <geom name="index_tip" type="sphere" size="0.008" mass="0.005"/>
              </body>
            </body>
          </body>
          <body name="middle_L1" pos="-0.009653191 -0.015310271 -0.067853949" quat="0.728920771 -0.100652385 0.672921022 -0.0756366669">
            <joint name="middle_q1" axis="0 0 1" range="0 2.0943951" damping="0.05" armature="0.001"/>
            <geom type="capsule" fromto="0 0 0 0.038472723 0.003257695 0" size="0.008" mass="0.02"/>
            <body name="middle_L2" pos="0.038472723 0.003257695 0" quat="0.999108151 0 0 0.0422244429">
              <joint name="middle_q2" axis="0 0 1" range="0 2.6586" damping="0.05" armature="0.001"/>
              <geom type="capsule" fromto="0 0 0 0.035 -0.018 0" size="0.008" mass="0.02"/>
              <body name="middle_tip" pos="0.035 -0.018 0" quat="1 0 0 0">
                <geom name="middle_tip" type="sphere" size="0.008" mass="0.005"/>
              </body>
            </body>
          </body>
          <body name="ring_L1" pos="-0.02995426 -0.014212492 -0.067286105" quat="0.712473308 -0.0729479506 0.690472757 -0.101527108">
            <joint name="ring_q1" axis="0 0 1" range="0 2.0943951" damping="0.05" armature="0.001"/>
            <geom type="capsule" fromto="0 0 0 0.038472723 0.003257695 0" size="0.008" mass="0.02"/>
            <body name="ring_L2" pos="0.038472723 0.003257695 0" quat="0.999108151 0 0 0.0422244429">
              <joint name="ring_q2" axis="0 0 1" range="0 2.6586" damping="0.05" armature="0.001"/>
              <geom type="capsule" fromto="0 0 0 0.035 -0.018 0" size="0.008" mass="0.02"/>
              <body name="ring_tip" pos="0.035 -0.018 0" quat="1 0 0 0">
                <geom name="ring_tip" type="sphere" size="0.008" mass="0.005"/>
              </body>
            </body>
          </body>
          <body name="pinky_L1" pos="-0.049521293 -0.011004583 -0.063029065" quat="0.712968146 -0.0493647398 0.68833881 -0.124214446">
            <joint name="pinky_q1" axis="0 0 1" range="0 2.0943951" damping="0.05" armature="0.001"/>
            <geom type="capsule" fromto="0 0 0 0.038472723 0.003257695 0" size="0.008" mass="0.02"/>
            <body name="pinky_L2" pos="0.038472723 0.003257695 0" quat="0.999108151 0 0 0.0422244429">
              <joint name="pinky_q2" axis="0 0 1" range="0 2.6586" damping="0.05" armature="0.001"/>
              <geom type="capsule" fromto="0 0 0 0.035 -0.018 0" size="0.008" mass="0.02"/>
              <body name="pinky_tip" pos="0.035 -0.018 0" quat="1 0 0 0">
                <geom name="pinky_tip" type="sphere" size="0.008" mass="0.005"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <weld body1="palm" body2="target" solref="0.01 1"/>
    <joint joint1="index_q2" joint2="index_q1" polycoef="0.72349796 1.05851325 0 0 0" solref="0.005 1"/>
    <joint joint1="middle_q2" joint2="middle_q1" polycoef="0.72349796 1.05851325 0 0 0" solref="0.005 1"/>
    <joint joint1="ring_q2" joint2="ring_q1" polycoef="0.72349796 1.05851325 0 0 0" solref="0.005 1"/>
    <joint joint1="pinky_q2" joint2="pinky_q1" polycoef="0.72349796 1.05851325 0 0 0" solref="0.005 1"/>
  </equality>
  <actuator>
    <position name="thumb_q1" joint="thumb_q1" kp="8.0" ctrlrange="-2.0943951 0" forcerange="-1.2 1.2"/>
    <position name="thumb_q2" joint="thumb_q2" kp="8.0" ctrlrange="0 2.0943951" forcerange="-6 6"/>
    <position name="index_q1" joint="index_q1" kp="8.0" ctrlrange="0 2.0943951" forcerange="-6 6"/>
    <position name="middle_q1" joint="middle_q1" kp="8.0" ctrlrange="0 2.0943951" forcerange="-6 6"/>
    <position name="ring_q1" joint="ring_q1" kp="8.0" ctrlrange="0 2.0943951" forcerange="-6 6"/>
    <position name="pinky_q1" joint="pinky_q1" kp="8.0" ctrlrange="0 2.0943951" forcerange="-6 6"/>
  </actuator>
</mujoco>
