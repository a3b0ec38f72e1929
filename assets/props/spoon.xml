<!--
  The spoon standing handle-up in its holder.

  Frame: origin at the centre of the holder's base on the table, z up. The holder is a
  heavy disc (r 0.035 m, 0.3 kg) carrying a 12-gon tube (inner radius 0.0095 m, 0.07 m
  tall) that keeps the spoon within a few degrees of upright.

  The spoon's own frame is at its tip, z along the handle: a bowl (0.015 x 0.005 x 0.032 m)
  and a handle (0.008 x 0.004 m section) up to z = 0.176. `spoon_tip` marks the tip (what the
  stirring readout follows); `spoon_grasp` is 0.155 m up the handle, z pointing down
  (towards the tip), the fingers closing across the handle's 8 mm width (x).
-->
<mujoco model="spoon">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="spoon_holder">
      <geom type="box" condim="4" friction="0.9 0.02 0.001" rgba="0.30 0.55 0.35 1" mass="0.004"/>
    </default>
    <default class="spoon">
      <geom type="box" condim="4" friction="1.0 0.02 0.002" rgba="0.80 0.80 0.84 1"/>
      <site group="5" rgba="1 0.4 0.1 0.5" size="0.003"/>
    </default>
  </default>
  <worldbody>
    <body name="spoon_holder" childclass="spoon_holder">
      <freejoint name="spoon_holder"/>
      <geom name="spoon_holder_base" type="cylinder" size="0.035 0.005" pos="0 0 0.005" mass="0.3"/>
      <replicate count="12" euler="0 0 0.52359878">
        <geom name="spoon_holder_wall" size="0.0015 0.0034 0.035" pos="0.011 0 0.045"/>
      </replicate>
    </body>
    <body name="spoon" pos="0 0 0.0102" childclass="spoon">
      <freejoint name="spoon"/>
      <geom name="spoon_bowl" size="0.0075 0.0025 0.016" pos="0 0 0.016" mass="0.010"/>
      <geom name="spoon_handle" size="0.004 0.002 0.072" pos="0 0 0.104" mass="0.015"/>
      <site name="spoon_tip" pos="0 0 0.0"/>
      <site name="spoon_grasp" pos="0 0 0.155" quat="0 1 0 0"/>
    </body>
  </worldbody>
</mujoco>
