<!--
  The cup: an open-top mug, the target of every action.

  Frame: origin at the centre of the cup's base on the table, z up. The inner volume is a
  cylinder of radius 0.036 m from the inner bottom (z = 0.006) to the rim (z = 0.081); the
  site `cup_inner` has exactly that shape and is what the state readout tests particles,
  sugar cubes, the teabag and the spoon tip against. `cup_center` marks the centre of the
  inner bottom.

  Walls: a 16-gon of boxes whose inner faces are tangent to the inner circle; neighbouring
  boxes overlap at the outer corners so that nothing slips between them. They stand on the
  base disc 1 mm clear of the table, so that only the disc touches it (16 walls touching
  the table were 64 contacts, the most expensive thing in the scene). Mass 0.28 kg (a
  small ceramic mug), low centre of mass: it does not tip when a hand or a pour bumps it.
-->
<mujoco model="cup">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="cup">
      <geom type="box" condim="4" friction="0.9 0.02 0.001" solref="0.005 1" rgba="0.93 0.93 0.90 1" density="2200"/>
      <site group="5" rgba="0.2 0.6 1 0.3"/>
    </default>
  </default>
  <worldbody>
    <body name="cup" childclass="cup">
      <freejoint name="cup"/>
      <geom name="cup_bottom" type="cylinder" size="0.040 0.003" pos="0 0 0.003" mass="0.12"/>
      <replicate count="16" euler="0 0 0.39269908">
        <geom name="cup_wall" size="0.002 0.0082 0.040" pos="0.038 0 0.041" mass="0.01"/>
      </replicate>
      <site name="cup_inner" type="cylinder" size="0.036 0.0375" pos="0 0 0.0435"/>
      <site name="cup_center" type="sphere" size="0.004" pos="0 0 0.006"/>
    </body>
  </worldbody>
</mujoco>
