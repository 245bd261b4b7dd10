<!--
  Franka Emika Panda, written for this project from Franka's published
  kinematics (modified DH parameters of the Panda datasheet) and the link
  masses, centres of mass and inertias identified by Gaz et al., "Dynamic
  identification of the Franka Emika Panda robot with retrieval of feasible
  parameters using penalty-based optimization", RA-L 2019.

  Collision geometry is primitive (capsules, boxes): it is what the physics
  sees and what decides the speed of a step. Joint limits and torque limits
  are the datasheet's (87 Nm for joints 1-4, 12 Nm for joints 5-7, 70 N
  continuous gripper force).

  Frames: base at the origin of this file; the end effector site "ee" is the
  grasp point 0.105 m beyond the hand frame along its z axis (panda-gym's
  "grasp target"). The fingers are coupled (one tendon, one actuator), as the
  real gripper's mechanism couples them.
-->
<mujoco model="panda">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="panda">
      <joint armature="0.1" damping="1"/>
      <geom type="capsule" contype="2" conaffinity="1" rgba="0.95 0.95 0.95 1" group="0"/>
      <default class="panda_dark">
        <geom rgba="0.25 0.25 0.25 1"/>
      </default>
      <default class="finger_pad">
        <!-- Rubber pads: high friction and torsional friction (condim 4) so a
             grasped cube neither slides nor spins out of the hand.
             PAD_CONTACT_STIFFNESS, solref 0.004: the stiffest contact MuJoCo keeps stable
             at the 2 ms step (time constant 2 steps). panda-gym's finger links carry contact
             stiffness 30000 N/m and damping 1000 N s/m (getDynamicsInfo), a time constant of
             about 2 ms for a 1 kg cube; the softer 0.01 let closing pads squeeze a cube out
             sideways once the table friction is PyBullet's 0.25 (pick-and-place without noise
             0.934, now 0.996; scripts/bench_contact.py, docs/BENCHMARKS.md). -->
        <geom type="box" size="0.01 0.006 0.025" pos="0 0.006 0.03" condim="4"
              friction="1.0 0.01 0.0001" solref="0.004 1" solimp="0.95 0.99 0.001"
              rgba="0.25 0.25 0.25 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="link0" childclass="panda">
      <geom fromto="-0.04 0 0.03 -0.04 0 0.14" size="0.07"/>
      <body name="link1" pos="0 0 0.333" gravcomp="1">
        <inertial mass="4.970684" pos="0.003875 0.002081 -0.04762"
                  fullinertia="0.70337 0.70661 0.0091170 -0.00013900 0.0067720 0.019169"/>
        <joint name="joint1" axis="0 0 1" range="-2.8973 2.8973"/>
        <geom fromto="0 0 -0.19 0 0 -0.02" size="0.06"/>
        <body name="link2" quat="0.70710678 -0.70710678 0 0" gravcomp="1">
          <inertial mass="0.646926" pos="-0.003141 -0.02872 0.003495"
                    fullinertia="0.0079620 0.028110 0.025995 -0.0039250 0.010254 0.00070400"/>
          <joint name="joint2" axis="0 0 1" range="-1.7628 1.7628"/>
          <geom fromto="0 0 -0.06 0 0 0.06" size="0.06"/>
          <geom fromto="0 -0.05 0 0 -0.22 0" size="0.06"/>
          <body name="link3" pos="0 -0.316 0" quat="0.70710678 0.70710678 0 0" gravcomp="1">
            <inertial mass="3.228604" pos="0.027518 0.039252 -0.066502"
                      fullinertia="0.037242 0.036155 0.010830 -0.0047610 -0.011396 -0.012805"/>
            <joint name="joint3" axis="0 0 1" range="-2.8973 2.8973"/>
            <geom fromto="0 0 -0.12 0 0 -0.03" size="0.055"/>
            <geom fromto="0.0825 0 -0.06 0.0825 0 0.04" size="0.055"/>
            <body name="link4" pos="0.0825 0 0" quat="0.70710678 0.70710678 0 0" gravcomp="1">
              <inertial mass="3.587895" pos="-0.05317 0.104419 0.027454"
                        fullinertia="0.025853 0.019552 0.028323 0.0077960 -0.0013320 0.0086410"/>
              <joint name="joint4" axis="0 0 1" range="-3.0718 -0.0698"/>
              <geom fromto="-0.0825 0.06 0 -0.0825 0.12 0" size="0.055"/>
              <body name="link5" pos="-0.0825 0.384 0" quat="0.70710678 -0.70710678 0 0" gravcomp="1">
                <inertial mass="1.225946" pos="-0.011953 0.041065 -0.038437"
                          fullinertia="0.035549 0.029474 0.0086270 -0.0021170 -0.0040370 0.00022900"/>
                <joint name="joint5" axis="0 0 1" range="-2.8973 2.8973"/>
                <geom fromto="0 0.02 -0.26 0 0.06 -0.1" size="0.045"/>
                <geom fromto="0 0 -0.06 0 0 0.02" size="0.05"/>
                <body name="link6" quat="0.70710678 0.70710678 0 0" gravcomp="1">
                  <inertial mass="1.666555" pos="0.060149 -0.014117 -0.010517"
                            fullinertia="0.0019640 0.0043540 0.0054330 0.00010900 -0.0011580 0.00034100"/>
                  <joint name="joint6" axis="0 0 1" range="-0.0175 3.7525"/>
                  <geom fromto="0 0 -0.03 0 0 0.03" size="0.05"/>
                  <geom fromto="0.02 0 0 0.088 0 0" size="0.045"/>
                  <body name="link7" pos="0.088 0 0" quat="0.70710678 0.70710678 0 0" gravcomp="1">
                    <inertial mass="0.735522" pos="0.010517 -0.004252 0.061597"
                              fullinertia="0.012516 0.010027 0.0048150 -0.00042800 -0.0011960 -0.00074100"/>
                    <joint name="joint7" axis="0 0 1" range="-2.8973 2.8973"/>
                    <geom class="panda_dark" fromto="0 0 -0.02 0 0 0.07" size="0.045"/>
                    <body name="hand" pos="0 0 0.107" quat="0.9238795 0 0 -0.3826834" gravcomp="1">
                      <inertial mass="0.73" pos="-0.01 0 0.03" diaginertia="0.001 0.0025 0.0017"/>
                      <geom type="box" size="0.025 0.1 0.03" pos="0 0 0.03"/>
                      <site name="ee" pos="0 0 0.105" size="0.005" rgba="1 0 0 0.5" group="4"/>
                      <!-- Wrist camera where the paper mounted its RealSense D415 (69 x 42
                           degree colour field of view): on the hand, looking down past the
                           fingers. MuJoCo cameras look along their -z axis. -->
                      <camera name="wrist_camera" pos="0.06 0 0.03" xyaxes="0 1 0 0.9848 0 0.1736"
                              fovy="42" resolution="640 480"/>
                      <body name="left_finger" pos="0 0 0.0584" gravcomp="1">
                        <inertial mass="0.015" pos="0 0.01 0.03" diaginertia="2.375e-6 2.375e-6 7.5e-7"/>
                        <joint name="finger_left" type="slide" axis="0 1 0" range="0 0.04" armature="0.01"/>
                        <geom class="finger_pad" name="left_pad"/>
                      </body>
                      <body name="right_finger" pos="0 0 0.0584" quat="0 0 0 1" gravcomp="1">
                        <inertial mass="0.015" pos="0 0.01 0.03" diaginertia="2.375e-6 2.375e-6 7.5e-7"/>
                        <joint name="finger_right" type="slide" axis="0 1 0" range="0 0.04" armature="0.01"/>
                        <geom class="finger_pad" name="right_pad"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="gripper_width">
      <joint joint="finger_left" coef="1"/>
      <joint joint="finger_right" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <joint joint1="finger_left" joint2="finger_right" solref="0.005 1"/>
  </equality>

  <actuator>
    <!-- Joint position servos (the Franka's own joint impedance controller in
         spirit); the task-space controller in robot.py sets their targets. -->
    <position name="joint1" joint="joint1" kp="4500" kv="120" forcerange="-87 87"/>
    <position name="joint2" joint="joint2" kp="4500" kv="120" forcerange="-87 87"/>
    <position name="joint3" joint="joint3" kp="3500" kv="100" forcerange="-87 87"/>
    <position name="joint4" joint="joint4" kp="3500" kv="100" forcerange="-87 87"/>
    <position name="joint5" joint="joint5" kp="2000" kv="40" forcerange="-12 12"/>
    <position name="joint6" joint="joint6" kp="2000" kv="40" forcerange="-12 12"/>
    <position name="joint7" joint="joint7" kp="2000" kv="40" forcerange="-12 12"/>
    <position name="gripper" tendon="gripper_width" kp="2000" kv="40" ctrlrange="0 0.08" forcerange="-70 70"/>
  </actuator>
</mujoco>
