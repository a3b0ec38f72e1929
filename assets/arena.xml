<!--
  The arena: a table whose top face is the world plane z = 0, the floor 0.75 m below,
  lights and the cameras the renderer and the recorder use.

  The YuMi stands on the table at the world origin facing +x (its body frame 0.10 m above
  the top, as in assets/yumi.xml); the props stand in front of it, x 0.30 ... 0.50 m.
  Cameras: `front` (facing the robot across the table), `overview` (front right, high),
  `top` (straight down on the props, +x up in the image), `left` (from the left arm's side).
-->
<mujoco model="tea_arena">
  <compiler angle="radian" autolimits="true"/>
  <visual>
    <global offwidth="1920" offheight="1080"/>
    <quality shadowsize="4096"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="arena_floor" type="2d" builtin="checker" rgb1="0.30 0.32 0.36" rgb2="0.24 0.26 0.30"
             width="512" height="512"/>
    <material name="arena_floor" texture="arena_floor" texrepeat="8 8"/>
    <texture name="arena_wood" type="2d" builtin="flat" rgb1="0.62 0.48 0.34" width="64" height="64"
             mark="random" markrgb="0.58 0.44 0.31" random="0.3"/>
    <material name="arena_wood" texture="arena_wood" texrepeat="4 4" specular="0.2"/>
  </asset>
  <worldbody>
    <light name="arena_key" pos="0.9 -0.6 1.8" dir="-0.45 0.3 -0.85" directional="true" castshadow="true"
           diffuse="0.55 0.55 0.55"/>
    <light name="arena_fill" pos="-0.5 0.8 1.6" dir="0.3 -0.4 -0.85" directional="true" castshadow="false"
           diffuse="0.25 0.25 0.25"/>
    <geom name="floor" type="plane" size="3 3 0.05" pos="0 0 -0.75" material="arena_floor"/>
    <geom name="table" type="box" size="0.625 0.75 0.02" pos="0.175 0 -0.02" material="arena_wood"
          condim="3" friction="0.8 0.02 0.001"/>
    <!-- Legs are for the picture only: nothing reaches them. -->
    <geom name="table_leg_0" type="cylinder" size="0.025 0.355" pos="0.74 0.7 -0.395" contype="0" conaffinity="0"
          material="arena_wood"/>
    <geom name="table_leg_1" type="cylinder" size="0.025 0.355" pos="0.74 -0.7 -0.395" contype="0" conaffinity="0"
          material="arena_wood"/>
    <geom name="table_leg_2" type="cylinder" size="0.025 0.355" pos="-0.39 0.7 -0.395" contype="0" conaffinity="0"
          material="arena_wood"/>
    <geom name="table_leg_3" type="cylinder" size="0.025 0.355" pos="-0.39 -0.7 -0.395" contype="0" conaffinity="0"
          material="arena_wood"/>
    <camera name="front" pos="1.15 0 0.62" xyaxes="0 1 0 -0.5661 0 0.8243" fovy="45"/>
    <camera name="overview" pos="1.2 -1.0 1.0" xyaxes="0.6897 0.7241 0 -0.3565 0.3395 0.8705" fovy="42"/>
    <camera name="top" pos="0.40 0 1.0" xyaxes="0 -1 0 1 0 0" fovy="45"/>
    <camera name="left" pos="0.42 0.85 0.45" xyaxes="-0.9997 0.0235 0 -0.0100 -0.4256 0.9049" fovy="50"/>
  </worldbody>
</mujoco>
