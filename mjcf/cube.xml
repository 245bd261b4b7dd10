<!-- A 4 cm cube on a free joint (panda-gym's block). Mass and colour are set
     per task when it is attached. Sliding friction 0.25: PyBullet's combined cube-table and
     cube-cube friction in panda-gym (0.5 x 0.5; see mjcf/scene.xml, PYBULLET_CUBE_TABLE_FRICTION).
     Finger-cube contacts take the pads' 1.0 (MuJoCo uses the larger of the two). -->
<mujoco model="cube">
  <worldbody>
    <body name="cube">
      <freejoint name="joint"/>
      <geom name="geom" type="box" size="0.02 0.02 0.02" mass="1.0" friction="0.25 0.005 0.0001"
            condim="4" rgba="0.1 0.55 0.9 1"/>
    </body>
  </worldbody>
</mujoco>
