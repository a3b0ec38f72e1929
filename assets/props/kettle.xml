<!--
  The electric kettle, its water, and its switch.

  Frame: origin at the centre of the base on the table, z up, the spout along +x. The scene
  turns the kettle so that the spout points at the cup.

  Body: a 12-gon of wall boxes (inner radius 0.040 m, inner height 0.080 m from z = 0.005 to
  the lid at z = 0.085) closed by a lid. Like a teapot's, the spout leaves at the bottom:
  the front wall segment (+x) stands above a mouth from the inner bottom (z = 0.005) to
  z = 0.032 into a closed tube rising at 35 degrees, 0.021 m wide, 0.022 m high inside and
  0.07 m long, whose tip (`kettle_spout`, x along the outflow; z = 0.054, 0.045 m beyond the
  wall) stands above the water at rest (z < 0.025). Water leaves only through the tip, once
  the kettle is tipped forward (about its y axis) past the tube's rise: tilted slowly, the
  first particle runs out at about 32 degrees and a quarter of them by 38 degrees. (A mouth
  higher up the wall held the water back until the kettle was tipped past 90 degrees: the
  particles lie in the front corner, below it.)

  Grasp: a bail handle across the top, a bar along y of 0.016 m square section at z = 0.147;
  `kettle_grasp` is its centre with z pointing down (the top-down approach) and x across the
  bar (the fingers close along x). Tilting about the bar pours.

  Switch: `kettle_button`, a push button on a ledge at the back (-x), a slide joint along z
  with a spring (600 N/m, 8 mm of travel to a stiff end stop: 3 N latches it at 5 mm); a
  foot under the ledge keeps a press inside the kettle's base, so it cannot tip the kettle.
  `kettle_switch` is the centre of its top face, z pointing down (the direction a finger
  presses). The latch and the heating are software (teabot/kettle.py) driven by this
  joint's position.

  Water: 32 spheres (r 0.005 m, 2 g each) in two 4 x 4 layers on the kettle's bottom, the
  upper one in the hollows of the lower, free bodies of their own (siblings of the kettle,
  not children). Frictionless contacts (condim 1, priority over the walls) let them flow
  like a coarse liquid; a light drag on their free joints (0.01 N s/m: a 2 g sphere falls
  at up to 2 m/s) brings a pile to rest, so that it can sleep.
  Mass: kettle 0.33 kg + water 0.064 kg = 0.39 kg, within the YuMi's 0.5 kg payload.
-->
<mujoco model="kettle">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="kettle">
      <geom type="box" condim="4" friction="0.9 0.02 0.001" rgba="0.72 0.74 0.78 1" mass="0.01"/>
      <site group="5" rgba="1 0.4 0.1 0.5" size="0.004"/>
      <default class="kettle_handle">
        <geom rgba="0.12 0.12 0.12 1" condim="4" friction="1.2 0.02 0.002"/>
      </default>
    </default>
    <default class="water">
      <geom type="sphere" size="0.005" mass="0.002" condim="1" priority="2" solref="0.004 1"
            rgba="0.25 0.55 0.95 1"/>
    </default>
  </default>
  <worldbody>
    <body name="kettle" childclass="kettle">
      <freejoint name="kettle"/>
      <geom name="kettle_bottom" type="cylinder" size="0.044 0.0025" pos="0 0 0.0025" mass="0.06"/>
      <!-- Eleven of twelve wall segments; the twelfth (+x) stands above the spout's mouth. -->
      <frame euler="0 0 0.52359878">
        <replicate count="11" euler="0 0 0.52359878">
          <geom name="kettle_wall" size="0.002 0.0120 0.040" pos="0.042 0 0.045"/>
        </replicate>
      </frame>
      <geom name="kettle_front" size="0.002 0.0120 0.0265" pos="0.042 0 0.0585"/>
      <geom name="kettle_lid" type="cylinder" size="0.046 0.002" pos="0 0 0.087" mass="0.03"/>
      <!-- Spout: a rectangular tube from the window, its floor at the window's lower edge. -->
      <frame pos="0.040 0 0.005" euler="0 -0.61086524 0">
        <geom name="kettle_spout_floor" size="0.035 0.0128 0.002" pos="0.035 0 -0.002"/>
        <geom name="kettle_spout_roof" size="0.035 0.0128 0.002" pos="0.035 0 0.024"/>
        <geom name="kettle_spout_side_l" size="0.035 0.002 0.013" pos="0.035 0.0126 0.011"/>
        <geom name="kettle_spout_side_r" size="0.035 0.002 0.013" pos="0.035 -0.0126 0.011"/>
        <site name="kettle_spout" pos="0.070 0 0.011"/>
        <!-- The water in the spout is the kettle's too (heated with it): the tube's inside. -->
        <site name="kettle_spout_inner" type="cylinder" size="0.011 0.035" pos="0.035 0 0.011"
              euler="0 1.57079633 0"/>
      </frame>
      <!-- Bail handle: two posts and a bar along y. -->
      <geom name="kettle_post_l" class="kettle_handle" size="0.006 0.004 0.026" pos="0 0.036 0.115"/>
      <geom name="kettle_post_r" class="kettle_handle" size="0.006 0.004 0.026" pos="0 -0.036 0.115"/>
      <geom name="kettle_bar" class="kettle_handle" size="0.008 0.040 0.008" pos="0 0 0.147"/>
      <site name="kettle_grasp" pos="0 0 0.147" quat="0 1 0 0"/>
      <site name="kettle_inner" type="cylinder" size="0.040 0.040" pos="0 0 0.045"/>
      <!-- The switch: a ledge at the back carrying the spring-loaded button. -->
      <geom name="kettle_ledge" size="0.013 0.015 0.004" pos="-0.056 0 0.062"/>
      <!-- A foot under the ledge, so that a press on the button stays inside the base. -->
      <geom name="kettle_foot" size="0.016 0.015 0.0025" pos="-0.054 0 0.0025"/>
      <body name="kettle_button" pos="-0.058 0 0.066">
        <joint name="kettle_button" type="slide" axis="0 0 1" range="-0.008 0" solreflimit="0.004 1" stiffness="600"
               damping="1" armature="0.01"/>
        <geom name="kettle_button" size="0.010 0.011 0.005" pos="0 0 0.014" mass="0.02"
              rgba="0.85 0.15 0.1 1"/>
        <site name="kettle_switch" pos="0 0 0.019" quat="0 1 0 0"/>
      </body>
    </body>
    <!-- 32 water particles on the kettle's bottom (inner bottom z = 0.005). -->
    <replicate count="2" offset="0.00525 0.00525 0.0075">
      <replicate count="4" offset="0 0.0105 0">
        <replicate count="4" offset="0.0105 0 0">
          <body name="water_" pos="-0.01575 -0.01575 0.0106">
            <joint type="free" damping="0.01"/>
            <geom class="water"/>
          </body>
        </replicate>
      </replicate>
    </replicate>
  </worldbody>
</mujoco>
