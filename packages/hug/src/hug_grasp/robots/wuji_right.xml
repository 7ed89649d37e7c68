<mujoco model="wuji_right">
  <compiler angle="radian"/>
  <default><geom contype="2" conaffinity="1" condim="4" friction="0.9 0.01 0.0001" solref="0.004 1" rgba="0.75 0.75 0.8 1"/></default>
  <worldbody>
    <body name="target" mocap="true"/>
    <body name="palm">
      <freejoint name="float"/>
      <geom type="box" pos="-0.00101005 -0.002283555 0.0459585" size="0.01844995 0.040717555 0.0549585" mass="0.3"/>
      <body name="finger1_link1" pos="0.0084399 0.020587 0.028893" quat="0.682219367 -0.61766904 0.0805047198 -0.382858567">
        <joint name="finger1_joint1" axis="0 1 0" range="0.0475 1.6033" damping="0.05" armature="0.001"/>
        <geom type="capsule" fromto="0 0 0 -0.0047549 -0.0058191 0.014132" size="0.009" mass="0.02"/>
        <body name="finger1_link2" pos="-0.0047549 -0.0058191 0.014132" quat="0.726252478 0.290850873 -0.0855911815 -0.616958067">
          <joint name="finger1_joint2" axis="0 1 0" range="-0.1387 0.9324" damping="0.05" armature="0.001"/>
          <geom type="capsule" fromto="0 0 0 -0.000266705 0.0009915016 0.03466562" size="0.009" mass="0.02"/>
          <body name="finger1_link3" pos="-0.000266705 0.0009915016 0.03466562" quat="0.815738877 0.0150036243 0.0212381873 0.577835543">
            <joint name="finger1_joint3" axis="0 1 0" range="-0.4642 1.5623" damping="0.05" armature="0.001"/>
            <geom type="capsule" fromto="0 0 0 0 0.0002 0.0295" size="0.009" mass="0.02"/>
            <body name="finger1_link4" pos="0 0.0002 0.0295" quat="1 0 0 0">
              <joint name="finger1_joint4" axis="0 1 0" range="-0.4699 1.5568" damping="0.05" armature="0.001"/>
              <geom type="capsule" fromto="0 0 0 -0.00105 -0.0002 0.0313" size="0.009" mass="0.02"/>
              <body name="thumb_tip" pos="-0.00105 -0.0002 0.0313" quat="1 0 0 0">
                <geom name="thumb_tip" type="sphere" size="0.009" mass="0.005"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="finger2_link1" pos="-0.0058701 0.029434 0.091917" quat="0.991688764 -0.0588294856 -0.0292754625 -0.110613901">
        <joint name="finger2_joint1" axis="0 1 0" range="-0.1585 1.5604" damping="0.05" armature="0.001"/>
        <geom type="capsule" fromto="0 0 0 0.0022 0 0.004" size="0.009" mass="0.02"/>
        <body name="finger2_link2" pos="0.0022 0 0.004" quat="0.707106897 0 0 0.707106666">
          <joint name="finger2_joint2" axis="0 1 0" range="-0.37 0.37" damping="0.05" armature="0.001"/>
          <geom type="capsule" fromto="0 0 0 0 0.00475 0.04361769" size="0.009" mass="0.02"/>
          <body name="finger2_link3" pos="0 0.00475 0.04361769" quat="0.707011784 0 0 -0.707201765">
            <joint name="finger2_joint3" axis="0 1 0" range="-0.4777 1.5485" damping="0.05" armature="0.001"/>
            <geom type="capsule" fromto="0 0 0 0 -0.0002 0.0295" size="0.009" mass="0.02"/>
            <body name="finger2_link4" pos="0 -0.0002 0.0295" quat="1 0 0 0">
              <joint name="finger2_joint4" axis="0 1 0" range="-0.4683 1.5753" damping="0.05" armature="0.001"/>
              <geom type="capsule" fromto="0 0 0 -0.00105 0.0002 0.0267" size="0.009" mass="0.02"/>
              <body name="index_tip" pos="-0.00105 0.0002 0.0267" quat="1 0 0 0">
                <geom name="index_tip" type="sphere" size="0.009" mass="0.005"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="finger3_link1" pos="-0.01046 0.0074615 0.089544" quat="0.999048189 -1.26848249e-05 -0.0436191618 0.000290547339">
        <joint name="finger3_joint1" axis="0 1 0" range="-0.1644 1.5516" damping="0.05" armature="0.001"/>
        <geom type="capsule" fromto="0 0 0 0.0022 0 0.004" size="0.009" mass="0.02"/>
        <body name="finger3_link2" pos="0.0022 0 0.004" quat="0.707106897 0 0 0.707106666">
          <joint name="finger3_joint2" axis="0 1 0" range="-0.37 0.37" damping="0.05" armature="0.001"/>
          <geom type="capsule" fromto="0 0 0 0 0.00475 0.04361769" size="0.009" mass="0.02"/>
          <body name="finger3_link3" pos="0 0.00475 0.04361769" quat="0.707011784 0 0 -0.707201765">
            <joint name="finger3_joint3" axis="0 1 0" range="-0.4739 1.5512" damping="0.05" armature="0.001"/>
            <geom type="capsule" fromto="0 0 0 0 -0.0002 0.0295" size="0.009" mass="0.02"/>
            <body name="finger3_link4" pos="0 -0.0002 0.0295" quat="1 0 0 0">
              <joint name="finger3_joint4" axis="0 1 0" range="-0.4684 1.5745" damping="0.05" armature="0.001"/>
              <geom type="capsule" fromto="0 0 0 -0.001049087 0.0002010395 0.0267" size="0.009" mass="0.02"/>
              <body name="middle_tip" pos="-0.001049087 0.0002010395 0.0267" quat="1 0 0 0">
                <geom name="middle_tip" type="sphere" size="0.009" mass="0.005"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="finger4_link1" pos="-0.0076649 -0.013712 0.084429" quat="0.997788567 0.0461019344 -0.0405883727 0.0254002106">
        <joint name="finger4_joint1" axis="0 1 0" range="-0.1554 1.5585" damping="0.05" armature="0.001"/>
        <geom type="capsule" fromto="0 0 0 0.0022 0 0.004" size="0.009" mass="0.02"/>
        <body name="finger4_link2" pos="0.0022 0 0.004" quat="0.707106897 0 0 0.707106666">
          <joint name="finger4_joint2" axis="0 1 0" range="-0.37 0.37" damping="0.05" armature="0.001"/>
          <geom type="capsule" fromto="0 0 0 0 0.00475 0.04361769" size="0.009" mass="0.02"/>
          <body name="finger4_link3" pos="0 0.00475 0.04361769" quat="0.707011784 0 0 -0.707201765">
            <joint name="finger4_joint3" axis="0 1 0" range="-0.4765 1.5487" damping="0.05" armature="0.001"/>
            <geom type="capsule" fromto="0 0 0 0 -0.0002 0.0295" size="0.009" mass="0.02"/>
            <body name="finger4_link4" pos="0 -0.0002 0.0295" quat="1 0 0 0">
              <joint name="finger4_joint4" axis="0 1 0" range="-0.4777 1.5634" damping="0.05" armature="0.001"/>
              <geom type="capsule" fromto="0 0 0 -0.00105961 0.0001904508 0.0267" size="0.009" mass="0.02"/>
              <body name="ring_tip" pos="-0.00105961 0.0001904508 0.0267" quat="1 0 0 0">
                <geom name="ring_tip" type="sphere" size="0.009" mass="0.005"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="finger5_link1" pos="-0.002268651 -0.03400111 0.07428134" quat="0.990869288 0.0993173401 -0.0383254502 0.0827362115">
        <joint name="finger5_joint1" axis="0 1 0" range="-0.1626 1.5585" damping="0.05" armature="0.001"/>
        <geom type="capsule" fromto="0 0 0 0.0022 0 0.004" size="0.009" mass="0.02"/>
        <body name="finger5_link2" pos="0.0022 0 0.004" quat="0.707106897 0 0 0.707106666">
          <joint name="finger5_joint2" axis="0 1 0" range="-0.37 0.37" damping="0.05" armature="0.001"/>
          <geom type="capsule" fromto="0 0 0 0 0.00475 0.04361769" size="0.009" mass="0.02"/>
          <body name="finger5_link3" pos="0 0.00475 0.04361769" quat="0.707011784 0 0 -0.707201765">
            <joint name="finger5_joint3" axis="0 1 0" range="-0.4768 1.549" damping="0.05" armature="0.001"/>
            <geom type="capsule" fromto="0 0 0 0 -0.0002 0.0295" size="0.009" mass="0.02"/>
            <body name="finger5_link4" pos="0 -0.0002 0.0295" quat="1 0 0 0">
              <joint name="finger5_joint4" axis="0 1 0" range="-0.4683 1.5735" damping="0.05" armature="0.001"/>
              <geom type="capsule" fromto="0 0 0 -0.001044639 0.0002113095 0.0267" size="0.009" mass="0.02"/>
              <body name="pinky_tip" pos="-0.001044639 0.0002113095 0.0267" quat="1 0 0 0">
                <geom name="pinky_tip" type="sphere" size="0.009" mass="0.005"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <weld body1="palm" body2="target" solref="0.01 1"/>
  </equality>
  <actuator>
    <position name="finger1_joint1" joint="finger1_joint1" kp="8.0" ctrlrange="0.0475 1.6033" forcerange="-0.4452 0.4452"/>
    <position name="finger1_joint2" joint="finger1_joint2" kp="8.0" ctrlrange="-0.1387 0.9324" forcerange="-0.4259 0.4259"/>
    <position name="finger1_joint3" joint="finger1_joint3" kp="8.0" ctrlrange="-0.4642 1.5623" forcerange="-0.1888 0.1888"/>
    <position name="finger1_joint4" joint="finger1_joint4" kp="8.0" ctrlrange="-0.4699 1.5568" forcerange="-0.1468 0.1468"/>
    <position name="finger2_joint1" joint="finger2_joint1" kp="8.0" ctrlrange="-0.1585 1.5604" forcerange="-0.6188 0.6188"/>
    <position name="finger2_joint2" joint="finger2_joint2" kp="8.0" ctrlrange="-0.37 0.37" forcerange="-0.1822 0.1822"/>
    <position name="finger2_joint3" joint="finger2_joint3" kp="8.0" ctrlrange="-0.4777 1.5485" forcerange="-0.2251 0.2251"/>
    <position name="finger2_joint4" joint="finger2_joint4" kp="8.0" ctrlrange="-0.4683 1.5753" forcerange="-0.217 0.217"/>
    <position name="finger3_joint1" joint="finger3_joint1" kp="8.0" ctrlrange="-0.1644 1.5516" forcerange="-0.6494 0.6494"/>
    <position name="finger3_joint2" joint="finger3_joint2" kp="8.0" ctrlrange="-0.37 0.37" forcerange="-0.1827 0.1827"/>
    <position name="finger3_joint3" joint="finger3_joint3" kp="8.0" ctrlrange="-0.4739 1.5512" forcerange="-0.2078 0.2078"/>
    <position name="finger3_joint4" joint="finger3_joint4" kp="8.0" ctrlrange="-0.4684 1.5745" forcerange="-0.2018 0.2018"/>
    <position name="finger4_joint1" joint="finger4_joint1" kp="8.0" ctrlrange="-0.1554 1.5585" forcerange="-0.6389 0.6389"/>
    <position name="finger4_joint2" joint="finger4_joint2" kp="8.0" ctrlrange="-0.37 0.37" forcerange="-0.1832 0.1832"/>
    <position name="finger4_joint3" joint="finger4_joint3" kp="8.0" ctrlrange="-0.4765 1.5487" forcerange="-0.2249 0.2249"/>
    <position name="finger4_joint4" joint="finger4_joint4" kp="8.0" ctrlrange="-0.4777 1.5634" forcerange="-0.2044 0.2044"/>
    <position name="finger5_joint1" joint="finger5_joint1" kp="8.0" ctrlrange="-0.1626 1.5585" forcerange="-0.6441 0.6441"/>
    <position name="finger5_joint2" joint="finger5_joint2" kp="8.0" ctrlrange="-0.37 0.37" forcerange="-0.1798 0.1798"/>
    <position name="finger5_joint3" joint="finger5_joint3" kp="8.0" ctrlrange="-0.4768 1.549" forcerange="-0.2384 0.2384"/>
    <position name="finger5_joint4" joint="finger5_joint4" kp="8.0" ctrlrange="-0.4683 1.5735" forcerange="-0.1866 0.1866"/>
  </actuator>
</mujoco>
