<!--
  The teabag on its saucer.

  Frame: origin at the centre of the saucer's base on the table, z up. The saucer is a disc
  (r 0.05 m, 6 mm thick, 0.12 kg) with a low rim. The teabag is a flat bag (0.040 x 0.034 x
  0.008 m) with a stiff tag standing up from its middle (0.006 m thick across x, 0.024 m wide,
  0.022 m tall): the gripper takes the tag from above, the fingers closing across its
  thickness. 5 g in all. `teabag_grasp` is on the tag, z pointing down.
-->
<mujoco model="teabag">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="teabag">
      <geom type="box" condim="4" friction="1.0 0.02 0.002" solref="0.005 1" rgba="0.86 0.80 0.66 1"/>
      <site group="5" rgba="1 0.4 0.1 0.5" size="0.003"/>
    </default>
    <default class="saucer">
      <geom type="box" condim="4" friction="0.9 0.02 0.001" rgba="0.93 0.93 0.90 1" mass="0.005"/>
    </default>
  </default>
  <worldbody>
    <body name="saucer" childclass="saucer">
      <freejoint name="saucer"/>
      <geom name="saucer_plate" type="cylinder" size="0.050 0.003" pos="0 0 0.003" mass="0.12"/>
      <replicate count="12" euler="0 0 0.52359878">
        <geom name="saucer_rim" size="0.002 0.0140 0.003" pos="0.050 0 0.008"/>
      </replicate>
    </body>
    <body name="teabag" pos="0 0 0.0061" childclass="teabag">
      <freejoint name="teabag"/>
      <geom name="teabag_bag" size="0.020 0.017 0.004" pos="0 0 0.004" mass="0.004"/>
      <geom name="teabag_tag" size="0.003 0.012 0.011" pos="0 0 0.019" mass="0.001" rgba="0.85 0.2 0.2 1"/>
      <site name="teabag_grasp" pos="0 0 0.024" quat="0 1 0 0"/>
    </body>
  </worldbody>
</mujoco>
