<!--
  The workspace shared by every task: panda-gym's table (1.1 m x 0.7 m, top
  at z = 0, centred at x = -0.3), the physics settings (2 ms steps; 20 of
  them make one 40 ms control step), lights and a front camera. The robot,
  the cubes and the goal markers are attached to it by torchrl_demoaug.sim.
-->
<mujoco model="panda_table_scene">
  <compiler angle="radian" autolimits="true"/>
  <!-- Elliptic friction cones with a high impratio keep a pinched cube from
       creeping out of the fingers (MuJoCo's advice for grasping). -->
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <size memory="2M"/>
  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.3 0.32 0.35" rgb2="0.25 0.27 0.3" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="table" rgba="0.55 0.5 0.45 1"/>
  </asset>
  <worldbody>
    <light name="key" pos="0.2 -0.6 1.5" dir="-0.2 0.4 -1" directional="true" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <light name="fill" pos="-0.6 0.6 1.2" dir="0.4 -0.4 -1" directional="true" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="2 2 0.1" pos="0 0 -0.4" material="floor" contype="0" conaffinity="0"/>
    <!-- PYBULLET_CUBE_TABLE_FRICTION: sliding friction 0.25, the cube-table friction panda-gym's
         PyBullet scene actually has. panda-gym gives the table and the cubes PyBullet's default
         lateral friction 0.5 each, and Bullet multiplies the two bodies' values (0.5 x 0.5; measured:
         a 1 kg cube slides at 2.5 N, scripts/bench_contact.py); MuJoCo takes the larger of two
         geoms' frictions, so both geoms carry the product. At 0.5 the top-face drag of a push tipped
         the cube (the drag at the top edge against 0.5 (m g + N) at the bottom is just what tips a
         cube): push_drag's augmentation share at the training settings 0.40 -> 0.74 (128 attempts;
         docs/ENVIRONMENTS.md, docs/BENCHMARKS.md). -->
    <geom name="table" type="box" size="0.55 0.35 0.2" pos="-0.3 0 -0.2" material="table" friction="0.25 0.005 0.0001"/>
    <frame name="robot_base" pos="-0.6 0 0"/>
    <camera name="front" pos="0.5 -0.6 0.5" xyaxes="0.695 0.719 0 -0.332 0.322 0.887" fovy="50"/>
  </worldbody>
</mujoco>
