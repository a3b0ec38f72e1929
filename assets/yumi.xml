<!--
  ABB YuMi (IRB 14000), robot only, built from primitive geoms after
  the fact sheet docs/yumi.md (quaternions are w x y z, every joint turns about its local z).

  Frames. `yumi_body` is the fact sheet's body frame, which sits 0.10 m above the mounting
  surface. Standalone, the mounting surface is the world plane z = 0, so yumi_body is at
  z = 0.10; the tea scene attaches this body the same way: 0.10 m above the table top,
  which is world z = 0 there too.

  Chains. Each arm runs j1, j2, j7, j3, j4, j5, j6 (ABB's axis 7, the "arm angle", is the third
  joint), bodies yumi_link_{1..7}_{l,r}; link_7 is the flange. The smart gripper is mounted
  on the flange at (0, 0, 0.007), turned by pi about z. Its base body gripper_{l,r}_base
  carries two prismatic fingers gripper_{l,r}_finger (joint gripper_{l,r}_joint, slides along
  +x of the gripper base) and gripper_{l,r}_finger_m (joint gripper_{l,r}_joint_m, the mirror
  image: turned by pi about z, so it slides along -x). 0 = closed, 0.025 m = open, per finger.
  The TCP site tcp_{l,r} is 0.13 m along +z of the gripper base, between the finger tips;
  its z axis points out of the gripper (the approach direction).

  Masses. Public YuMi descriptions carry 2 kg placeholders; the real robot weighs 38 kg.
  Here: body 21.5 kg; per arm links 2.0, 1.8, 1.4, 1.2, 0.9, 0.5, 0.2 kg (8.0 kg, heavy at the
  shoulder, light at the wrist) plus the 0.23 kg gripper (base 0.19 kg, fingers 0.02 kg each):
  21.5 + 2 * 8.23 = 37.96 kg.

  Control. The real controller compensates gravity, so every arm and gripper body has
  gravcomp="1": gravity of the robot's own links is cancelled by a passive force and the
  joint-position actuators only have to carry payload and inertia. The arm actuators are
  PD position servos (kp, kv per joint class) with torque limits sized for a 0.5 kg payload
  at full reach plus acceleration margin. Joint armature models the reflected rotor inertia
  of the harmonic drives and keeps the servos stable at a 2 ms time step. Each gripper has one
  position actuator on the tendon gripper_{l,r}_span = q + q_m (the finger gap, 0 ... 0.05 m),
  force-limited to 20 N per finger; an equality keeps the two fingers symmetric.
  Use integrator="implicitfast" in scenes (the servo damping kv is then integrated implicitly).

  Gripper damping lives in the finger joints, not in the actuator. The span tendon couples two
  dofs on different branches of the tree (each finger hangs from the gripper base), and MuJoCo
  integrates velocity forces of such cross-branch tendons and actuators explicitly (4.2.0, bug
  fix 42; 4.1 treated them partly implicitly). A kv on the tendon is then past the explicit
  limit at the scene's 4 ms step (kv dt / m = 20 * 0.004 / 0.035 = 2.3 > 2; m is the tendon's
  inertia, two fingers of 0.07 kg with armature in series) and the fingers chatter. Joint damping
  is per dof and always implicit: damping 42 per finger is the old kv of 20 on the span (2 * kv,
  both fingers in the gap) plus the joint's own 2, so the closing is as damped as before (about
  1.25 of critical) on every release; only the actuator's stiffness, well inside the explicit
  limit (sqrt(kp / m) dt = 0.96), crosses the branches.

  Collisions. All geoms collide (contype = conaffinity = 1) with each other, the table and the
  props. MuJoCo already filters parent-child pairs; the <contact> excludes below remove the
  pairs two links apart whose capsules overlap at a joint.
-->
<mujoco model="yumi">
  <compiler angle="radian" autolimits="true"/>
  <option integrator="implicitfast" timestep="0.002"/>

  <default>
    <default class="yumi">
      <geom contype="1" conaffinity="1" condim="3" friction="0.8 0.02 0.001" solref="0.004 1"/>
      <joint axis="0 0 1" damping="0.5"/>
      <site group="4"/>
      <!-- Shoulder and elbow joints: large drives. -->
      <default class="yumi_major">
        <joint armature="0.12"/>
        <position kp="600" kv="40" forcerange="-40 40"/>
      </default>
      <!-- Forearm joints (j3, j4). -->
      <default class="yumi_minor">
        <joint armature="0.06"/>
        <position kp="300" kv="15" forcerange="-20 20"/>
      </default>
      <!-- Wrist joints (j5, j6): small drives, low inertia. -->
      <default class="yumi_wrist">
        <joint armature="0.02" damping="0.2"/>
        <position kp="80" kv="3" forcerange="-7 7"/>
      </default>
      <default class="link">
        <geom type="capsule" rgba="0.82 0.82 0.80 1"/>
      </default>
      <default class="finger">
        <!-- damping: the gripper servo's (see the header), implicit on every integrator. -->
        <joint type="slide" axis="1 0 0" range="0 0.025" armature="0.05" damping="42"/>
        <!-- Rubber pads: high sliding friction and torsional friction (condim 4), so that
             a pinch resists both slipping and twisting of the held object. -->
        <geom type="box" size="0.0055 0.0105 0.026" pos="0.0055 0.0065 0.026" mass="0.02"
              condim="4" friction="1.5 0.02 0.002" priority="1" rgba="0.15 0.15 0.15 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Mounted 0.10 m above the surface (here the world plane; in the scene the table top, world z = 0). -->
    <body name="yumi_body" childclass="yumi" pos="0 0 0.1">
      <!-- The body outline is x in [-0.361, 0.135], y in +-0.200, z in [-0.100, 0.471]; it is
           filled by a foot, a torso behind the shoulders and a head block, so that the arms,
           which fold close to the body, do not sit inside its collision volume. -->
      <geom name="yumi_foot" type="box" size="0.248 0.2 0.05" pos="-0.113 0 -0.05" mass="9"
            rgba="0.35 0.35 0.38 1"/>
      <geom name="yumi_torso" type="box" size="0.14 0.1 0.19" pos="-0.221 0 0.19" mass="9"
            rgba="0.82 0.82 0.80 1"/>
      <geom name="yumi_head" type="box" size="0.11 0.055 0.07" pos="-0.03 0 0.40" mass="3.5"
            rgba="0.82 0.82 0.80 1"/>

      <!-- ===================== left arm ===================== -->
      <body name="yumi_link_1_l" pos="0.05355 0.0725 0.41492" quat="0.21763 0.40848 0.31344 0.82918" gravcomp="1">
        <joint name="yumi_joint_1_l" class="yumi_major" range="-2.94088 2.94088"/>
        <geom name="yumi_link_1_l" class="link" fromto="0 0 0 0.03 0 0.1" size="0.06" mass="2.0"/>
        <body name="yumi_link_2_l" pos="0.03 0 0.1" quat="0.70711 0.70711 0 0" gravcomp="1">
          <joint name="yumi_joint_2_l" class="yumi_major" range="-2.50455 0.75922"/>
          <geom name="yumi_link_2_l" class="link" fromto="0 0 0 -0.03 0.17283 0" size="0.048" mass="1.8"/>
          <body name="yumi_link_3_l" pos="-0.03 0.17283 0" quat="0.70711 -0.70711 0 0" gravcomp="1">
            <joint name="yumi_joint_7_l" class="yumi_major" range="-2.94088 2.94088"/>
            <geom name="yumi_link_3_l" class="link" fromto="0 0 0 -0.04188 0 0.07873" size="0.047" mass="1.4"/>
            <body name="yumi_link_4_l" pos="-0.04188 0 0.07873" quat="0.5 0.5 -0.5 0.5" gravcomp="1">
              <joint name="yumi_joint_3_l" class="yumi_minor" range="-2.15548 1.39626"/>
              <geom name="yumi_link_4_l" class="link" fromto="0 0 0 0.0405 0.16461 0" size="0.048" mass="1.2"/>
              <body name="yumi_link_5_l" pos="0.0405 0.16461 0" quat="0.70711 -0.70711 0 0" gravcomp="1">
                <joint name="yumi_joint_4_l" class="yumi_minor" range="-5.06145 5.06145"/>
                <geom name="yumi_link_5_l" class="link" fromto="0 0 0 -0.027 0 0.10039" size="0.042" mass="0.9"/>
                <body name="yumi_link_6_l" pos="-0.027 0 0.10039" quat="0.70711 0.70711 0 0" gravcomp="1">
                  <joint name="yumi_joint_5_l" class="yumi_wrist" range="-1.53589 2.40855"/>
                  <geom name="yumi_link_6_l" class="link" fromto="0 0 0 0.027 0.029 0" size="0.033" mass="0.5"/>
                  <body name="yumi_link_7_l" pos="0.027 0.029 0" quat="0.70711 -0.70711 0 0" gravcomp="1">
                    <joint name="yumi_joint_6_l" class="yumi_wrist" range="-3.99680 3.99680"/>
                    <geom name="yumi_link_7_l" type="cylinder" size="0.0315 0.012" pos="0 0 -0.005" mass="0.2"
                          rgba="0.3 0.3 0.3 1"/>
                    <site name="flange_l" pos="0 0 0"/>
                    <body name="gripper_l_base" pos="0 0 0.007" quat="0 0 0 1" gravcomp="1">
                      <geom name="gripper_l_base" type="box" size="0.0416 0.0345 0.0465" pos="0 0 0.0465"
                            mass="0.19" rgba="0.25 0.25 0.28 1"/>
                      <site name="tcp_l" pos="0 0 0.13" group="3" size="0.006" rgba="1 0.3 0.3 1"/>
                      <body name="gripper_l_finger" pos="0 -0.0065 0.0837" gravcomp="1">
                        <joint name="gripper_l_joint" class="finger"/>
                        <geom name="gripper_l_finger" class="finger"/>
                      </body>
                      <body name="gripper_l_finger_m" pos="0 0.0065 0.0837" quat="0 0 0 1" gravcomp="1">
                        <joint name="gripper_l_joint_m" class="finger"/>
                        <geom name="gripper_l_finger_m" class="finger"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- ===================== right arm ===================== -->
      <body name="yumi_link_1_r" pos="0.05355 -0.0725 0.41492" quat="0.21925 -0.40780 0.31429 -0.82877" gravcomp="1">
        <joint name="yumi_joint_1_r" class="yumi_major" range="-2.94088 2.94088"/>
        <geom name="yumi_link_1_r" class="link" fromto="0 0 0 0.03 0 0.1" size="0.06" mass="2.0"/>
        <body name="yumi_link_2_r" pos="0.03 0 0.1" quat="0.70711 0.70711 0 0" gravcomp="1">
          <joint name="yumi_joint_2_r" class="yumi_major" range="-2.50455 0.75922"/>
          <geom name="yumi_link_2_r" class="link" fromto="0 0 0 -0.03 0.17283 0" size="0.048" mass="1.8"/>
          <body name="yumi_link_3_r" pos="-0.03 0.17283 0" quat="0.70711 -0.70711 0 0" gravcomp="1">
            <joint name="yumi_joint_7_r" class="yumi_major" range="-2.94088 2.94088"/>
            <geom name="yumi_link_3_r" class="link" fromto="0 0 0 -0.04188 0 0.07873" size="0.047" mass="1.4"/>
            <body name="yumi_link_4_r" pos="-0.04188 0 0.07873" quat="0.5 0.5 -0.5 0.5" gravcomp="1">
              <joint name="yumi_joint_3_r" class="yumi_minor" range="-2.15548 1.39626"/>
              <geom name="yumi_link_4_r" class="link" fromto="0 0 0 0.0405 0.16461 0" size="0.048" mass="1.2"/>
              <body name="yumi_link_5_r" pos="0.0405 0.16461 0" quat="0.70711 -0.70711 0 0" gravcomp="1">
                <joint name="yumi_joint_4_r" class="yumi_minor" range="-5.06145 5.06145"/>
                <geom name="yumi_link_5_r" class="link" fromto="0 0 0 -0.027 0 0.10039" size="0.042" mass="0.9"/>
                <body name="yumi_link_6_r" pos="-0.027 0 0.10039" quat="0.70711 0.70711 0 0" gravcomp="1">
                  <joint name="yumi_joint_5_r" class="yumi_wrist" range="-1.53589 2.40855"/>
                  <geom name="yumi_link_6_r" class="link" fromto="0 0 0 0.027 0.029 0" size="0.033" mass="0.5"/>
                  <body name="yumi_link_7_r" pos="0.027 0.029 0" quat="0.70711 -0.70711 0 0" gravcomp="1">
                    <joint name="yumi_joint_6_r" class="yumi_wrist" range="-3.99680 3.99680"/>
                    <geom name="yumi_link_7_r" type="cylinder" size="0.0315 0.012" pos="0 0 -0.005" mass="0.2"
                          rgba="0.3 0.3 0.3 1"/>
                    <site name="flange_r" pos="0 0 0"/>
                    <body name="gripper_r_base" pos="0 0 0.007" quat="0 0 0 1" gravcomp="1">
                      <geom name="gripper_r_base" type="box" size="0.0416 0.0345 0.0465" pos="0 0 0.0465"
                            mass="0.19" rgba="0.25 0.25 0.28 1"/>
                      <site name="tcp_r" pos="0 0 0.13" group="3" size="0.006" rgba="0.3 0.3 1 1"/>
                      <body name="gripper_r_finger" pos="0 -0.0065 0.0837" gravcomp="1">
                        <joint name="gripper_r_joint" class="finger"/>
                        <geom name="gripper_r_finger" class="finger"/>
                      </body>
                      <body name="gripper_r_finger_m" pos="0 0.0065 0.0837" quat="0 0 0 1" gravcomp="1">
                        <joint name="gripper_r_joint_m" class="finger"/>
                        <geom name="gripper_r_finger_m" class="finger"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- The body is welded to the world, so MuJoCo does not filter it against link_1; and links
         two or three apart overlap around the joints between them. -->
    <exclude body1="yumi_body" body2="yumi_link_1_l"/>
    <exclude body1="yumi_body" body2="yumi_link_2_l"/>
    <exclude body1="yumi_link_1_l" body2="yumi_link_3_l"/>
    <exclude body1="yumi_link_2_l" body2="yumi_link_4_l"/>
    <exclude body1="yumi_link_3_l" body2="yumi_link_5_l"/>
    <exclude body1="yumi_link_4_l" body2="yumi_link_6_l"/>
    <exclude body1="yumi_link_5_l" body2="yumi_link_7_l"/>
    <exclude body1="yumi_link_5_l" body2="gripper_l_base"/>
    <exclude body1="yumi_link_6_l" body2="gripper_l_base"/>
    <exclude body1="yumi_link_7_l" body2="gripper_l_finger"/>
    <exclude body1="yumi_link_7_l" body2="gripper_l_finger_m"/>
    <exclude body1="gripper_l_finger" body2="gripper_l_finger_m"/>
    <exclude body1="yumi_body" body2="yumi_link_1_r"/>
    <exclude body1="yumi_body" body2="yumi_link_2_r"/>
    <exclude body1="yumi_link_1_r" body2="yumi_link_3_r"/>
    <exclude body1="yumi_link_2_r" body2="yumi_link_4_r"/>
    <exclude body1="yumi_link_3_r" body2="yumi_link_5_r"/>
    <exclude body1="yumi_link_4_r" body2="yumi_link_6_r"/>
    <exclude body1="yumi_link_5_r" body2="yumi_link_7_r"/>
    <exclude body1="yumi_link_5_r" body2="gripper_r_base"/>
    <exclude body1="yumi_link_6_r" body2="gripper_r_base"/>
    <exclude body1="yumi_link_7_r" body2="gripper_r_finger"/>
    <exclude body1="yumi_link_7_r" body2="gripper_r_finger_m"/>
    <exclude body1="gripper_r_finger" body2="gripper_r_finger_m"/>
  </contact>

  <tendon>
    <!-- The finger gap: q + q_m (each finger's opening), 0 ... 0.05 m. -->
    <fixed name="gripper_l_span">
      <joint joint="gripper_l_joint" coef="1"/>
      <joint joint="gripper_l_joint_m" coef="1"/>
    </fixed>
    <fixed name="gripper_r_span">
      <joint joint="gripper_r_joint" coef="1"/>
      <joint joint="gripper_r_joint_m" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <!-- One motor drives both fingers on the real gripper: keep them symmetric. -->
    <joint name="gripper_l_mirror" joint1="gripper_l_joint_m" joint2="gripper_l_joint" polycoef="0 1 0 0 0"
           solref="0.005 1"/>
    <joint name="gripper_r_mirror" joint1="gripper_r_joint_m" joint2="gripper_r_joint" polycoef="0 1 0 0 0"
           solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="yumi_joint_1_l" joint="yumi_joint_1_l" class="yumi_major" ctrlrange="-2.94088 2.94088"/>
    <position name="yumi_joint_2_l" joint="yumi_joint_2_l" class="yumi_major" ctrlrange="-2.50455 0.75922"/>
    <position name="yumi_joint_7_l" joint="yumi_joint_7_l" class="yumi_major" ctrlrange="-2.94088 2.94088"/>
    <position name="yumi_joint_3_l" joint="yumi_joint_3_l" class="yumi_minor" ctrlrange="-2.15548 1.39626"/>
    <position name="yumi_joint_4_l" joint="yumi_joint_4_l" class="yumi_minor" ctrlrange="-5.06145 5.06145"/>
    <position name="yumi_joint_5_l" joint="yumi_joint_5_l" class="yumi_wrist" ctrlrange="-1.53589 2.40855"/>
    <position name="yumi_joint_6_l" joint="yumi_joint_6_l" class="yumi_wrist" ctrlrange="-3.99680 3.99680"/>
    <!-- ctrl = finger gap in m; 20 N per finger at most (the tendon's force acts on each finger).
         kv 0: the servo's damping is in the finger joints (see the header). -->
    <position name="gripper_l_joint" tendon="gripper_l_span" kp="2000" kv="0" ctrlrange="0 0.05"
              forcerange="-20 20"/>
    <position name="yumi_joint_1_r" joint="yumi_joint_1_r" class="yumi_major" ctrlrange="-2.94088 2.94088"/>
    <position name="yumi_joint_2_r" joint="yumi_joint_2_r" class="yumi_major" ctrlrange="-2.50455 0.75922"/>
    <position name="yumi_joint_7_r" joint="yumi_joint_7_r" class="yumi_major" ctrlrange="-2.94088 2.94088"/>
    <position name="yumi_joint_3_r" joint="yumi_joint_3_r" class="yumi_minor" ctrlrange="-2.15548 1.39626"/>
    <position name="yumi_joint_4_r" joint="yumi_joint_4_r" class="yumi_minor" ctrlrange="-5.06145 5.06145"/>
    <position name="yumi_joint_5_r" joint="yumi_joint_5_r" class="yumi_wrist" ctrlrange="-1.53589 2.40855"/>
    <position name="yumi_joint_6_r" joint="yumi_joint_6_r" class="yumi_wrist" ctrlrange="-3.99680 3.99680"/>
    <position name="gripper_r_joint" tendon="gripper_r_span" kp="2000" kv="0" ctrlrange="0 0.05"
              forcerange="-20 20"/>
  </actuator>
  <!-- qpos order: left arm (j1 j2 j7 j3 j4 j5 j6), left fingers, right arm, right fingers;
       ctrl order: left arm, left gripper gap, right arm, right gripper gap. -->
  <keyframe>
    <!-- ABB calibration pose: arms folded, flanges near (-0.016, +-0.184, 0.200) in the body frame. -->
    <key name="home"
         qpos="0 -2.2689 2.3562 0.5236 0 0.6981 0  0 0
               0 -2.2689 -2.3562 0.5236 0 0.6981 0  0 0"
         ctrl="0 -2.2689 2.3562 0.5236 0 0.6981 0  0
               0 -2.2689 -2.3562 0.5236 0 0.6981 0  0"/>
    <!-- Public YuMi driver's ready pose (degrees in the fact sheet), hands in front, grippers open. -->
    <key name="ready"
         qpos="-0.89291 -1.73486 0.62832 0.37647 1.87082 1.46800 1.65126  0.025 0.025
               0.89291 -1.73486 -0.62832 0.37647 -1.87082 1.46800 1.65126  0.025 0.025"
         ctrl="-0.89291 -1.73486 0.62832 0.37647 1.87082 1.46800 1.65126  0.05
               0.89291 -1.73486 -0.62832 0.37647 -1.87082 1.46800 1.65126  0.05"/>
    <!-- Start/return pose of the primitives, computed with the IK (teabot.motion): TCPs at
         (0.36, +-0.20, 0.25) in the standalone world (0.15 m above the body frame), pointing
         down, finger (gripper x) axes along +y (left) and -y (right); the arms are (nearly) y-mirror images, grippers open. -->
    <key name="work"
         qpos="-1.02064 -1.63196 0.99960 0.95397 2.17129 1.58689 0.81106  0.025 0.025
               1.01381 -1.62643 -1.00150 0.95299 -2.16907 1.58179 -0.80805  0.025 0.025"
         ctrl="-1.02064 -1.63196 0.99960 0.95397 2.17129 1.58689 0.81106  0.05
               1.01381 -1.62643 -1.00150 0.95299 -2.16907 1.58179 -0.80805  0.05"/>
  </keyframe>
</mujoco>
