<!-- A see-through 4 cm cube that shows where a block must go. Mocap, so the
     task can move it at reset; it never collides. -->
<mujoco model="goal_marker">
  <worldbody>
    <body name="marker" mocap="true">
      <geom name="geom" type="box" size="0.02 0.02 0.02" contype="0" conaffinity="0"
            rgba="0.1 0.55 0.9 0.3" group="1"/>
    </body>
  </worldbody>
</mujoco>
