<!-- A 4 cm cube on a free joint (panda-gym's block). Mass and colour are set
     per task when it is attached. -->
<mujoco model="cube">
  <worldbody>
    <body name="cube">
      <freejoint name="joint"/>
      <geom name="geom" type="box" size="0.02 0.02 0.02" mass="1.0" friction="0.5 0.005 0.0001"
            condim="4" rgba="0.1 0.55 0.9 1"/>
    </body>
  </worldbody>
</mujoco>
