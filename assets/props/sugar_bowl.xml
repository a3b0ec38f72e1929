<!--
  The sugar bowl and three sugar cubes.

  Frame: origin at the centre of the base on the table, z up. An open 16-gon bowl, inner
  radius 0.045 m, inner depth 0.030 m (bottom at z = 0.006, rim at z = 0.036): low enough
  for the gripper's 0.052 m pads to reach a cube on the bottom. Mass 0.32 kg.

  Cubes: `sugar_cube_0`, `_1`, `_2`, 0.016 m, 4 g, in a row along y on the bottom, 0.022 m
  apart (the 0.021 m wide pads fit between neighbours). `sugar_cube_<i>_grasp` sits 2 mm
  above each cube's centre, z pointing down, the fingers closing along x.
-->
<mujoco model="sugar_bowl">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="sugar_bowl">
      <geom type="box" condim="4" friction="0.9 0.02 0.001" rgba="0.80 0.30 0.25 1" mass="0.0075"/>
      <site group="5" rgba="1 0.4 0.1 0.5" size="0.004"/>
    </default>
    <default class="sugar_cube">
      <geom type="box" size="0.008 0.008 0.008" mass="0.004" condim="4" friction="1.0 0.02 0.002" solref="0.005 1"
            rgba="0.99 0.99 0.97 1"/>
      <site group="5" rgba="1 0.4 0.1 0.5" size="0.003" quat="0 1 0 0" pos="0 0 0.002"/>
    </default>
  </default>
  <worldbody>
    <body name="sugar_bowl" childclass="sugar_bowl">
      <freejoint name="sugar_bowl"/>
      <geom name="sugar_bowl_bottom" type="cylinder" size="0.049 0.003" pos="0 0 0.003" mass="0.2"/>
      <replicate count="16" euler="0 0 0.39269908">
        <geom name="sugar_bowl_wall" size="0.002 0.0099 0.0175" pos="0.047 0 0.0185"/>
      </replicate>
      <site name="sugar_bowl_inner" type="cylinder" size="0.045 0.015" pos="0 0 0.021"/>
    </body>
    <body name="sugar_cube_0" pos="0 -0.022 0.0141" childclass="sugar_cube">
      <freejoint name="sugar_cube_0"/>
      <geom name="sugar_cube_0"/>
      <site name="sugar_cube_0_grasp"/>
    </body>
    <body name="sugar_cube_1" pos="0 0 0.0141" childclass="sugar_cube">
      <freejoint name="sugar_cube_1"/>
      <geom name="sugar_cube_1"/>
      <site name="sugar_cube_1_grasp"/>
    </body>
    <body name="sugar_cube_2" pos="0 0.022 0.0141" childclass="sugar_cube">
      <freejoint name="sugar_cube_2"/>
      <geom name="sugar_cube_2"/>
      <site name="sugar_cube_2_grasp"/>
    </body>
  </worldbody>
</mujoco>
