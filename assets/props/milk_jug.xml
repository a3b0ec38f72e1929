<!--
  The milk jug and its milk: the kettle's shape, smaller and without a switch.

  Frame: origin at the centre of the base on the table, z up, the spout along +x (the scene
  turns it to point at the cup). Walls: a 12-gon, inner radius 0.032 m, inner height 0.065 m
  (z = 0.005 ... 0.070, lid above). The front segment stands above a mouth at the bottom
  (z = 0.005 ... 0.028) into a closed spout tube rising at 35 degrees (0.017 m wide, 0.019 m
  high, 0.065 m long inside); `milk_jug_spout` is the tube's exit (z = 0.050, 0.042 m beyond
  the wall), x along the outflow. It pours once tipped forward (about y) past the tube's
  rise: tilted slowly, the first particle runs out at about 38 degrees, a quarter by 43.

  Grasp: a bail bar along y at z = 0.128 (0.016 m square section); `milk_jug_grasp` at its
  centre, z pointing down, x across the bar.

  Milk: 24 spheres (r 0.004 m, 2 g) in two 4 x 3 layers on the bottom, free bodies of their
  own, frictionless and lightly damped like the water. Smaller than the water's, because
  the jug's mouth is 0.017 m wide: spheres of 0.010 m jammed in it (two abreast do not fit)
  and left over half the milk in the jug at any tilt. Mass: jug 0.19 kg + milk 0.048 kg.
-->
<mujoco model="milk_jug">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="milk_jug">
      <geom type="box" condim="4" friction="0.9 0.02 0.001" rgba="0.35 0.45 0.70 1" mass="0.006"/>
      <site group="5" rgba="1 0.4 0.1 0.5" size="0.004"/>
      <default class="milk_jug_handle">
        <geom rgba="0.12 0.12 0.12 1" condim="4" friction="1.2 0.02 0.002"/>
      </default>
    </default>
    <default class="milk">
      <geom type="sphere" size="0.004" mass="0.002" condim="1" priority="2" solref="0.004 1"
            rgba="0.97 0.96 0.92 1"/>
    </default>
  </default>
  <worldbody>
    <body name="milk_jug" childclass="milk_jug">
      <freejoint name="milk_jug"/>
      <geom name="milk_jug_bottom" type="cylinder" size="0.036 0.0025" pos="0 0 0.0025" mass="0.05"/>
      <frame euler="0 0 0.52359878">
        <replicate count="11" euler="0 0 0.52359878">
          <geom name="milk_jug_wall" size="0.002 0.0098 0.0325" pos="0.034 0 0.0375"/>
        </replicate>
      </frame>
      <geom name="milk_jug_front" size="0.002 0.0098 0.021" pos="0.034 0 0.049"/>
      <geom name="milk_jug_lid" type="cylinder" size="0.038 0.002" pos="0 0 0.072" mass="0.02"/>
      <frame pos="0.032 0 0.005" euler="0 -0.61086524 0">
        <geom name="milk_jug_spout_floor" size="0.0325 0.0125 0.002" pos="0.0325 0 -0.002"/>
        <geom name="milk_jug_spout_roof" size="0.0325 0.0125 0.002" pos="0.0325 0 0.021"/>
        <geom name="milk_jug_spout_side_l" size="0.0325 0.002 0.0115" pos="0.0325 0.0105 0.0095"/>
        <geom name="milk_jug_spout_side_r" size="0.0325 0.002 0.0115" pos="0.0325 -0.0105 0.0095"/>
        <site name="milk_jug_spout" pos="0.065 0 0.0095"/>
      </frame>
      <geom name="milk_jug_post_l" class="milk_jug_handle" size="0.005 0.004 0.024" pos="0 0.028 0.098"/>
      <geom name="milk_jug_post_r" class="milk_jug_handle" size="0.005 0.004 0.024" pos="0 -0.028 0.098"/>
      <geom name="milk_jug_bar" class="milk_jug_handle" size="0.008 0.032 0.008" pos="0 0 0.128"/>
      <site name="milk_jug_grasp" pos="0 0 0.128" quat="0 1 0 0"/>
      <site name="milk_jug_inner" type="cylinder" size="0.032 0.0325" pos="0 0 0.0375"/>
    </body>
    <!-- 24 milk particles on the jug's bottom (inner bottom z = 0.005). -->
    <replicate count="2" offset="0.00525 0.00525 0.0075">
      <replicate count="3" offset="0 0.0105 0">
        <replicate count="4" offset="0.0105 0 0">
          <body name="milk_" pos="-0.01575 -0.0105 0.0106">
            <joint type="free" damping="0.01"/>
            <geom class="milk"/>
          </body>
        </replicate>
      </replicate>
    </replicate>
  </worldbody>
</mujoco>
