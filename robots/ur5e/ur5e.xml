<!--
  UR5e arm only, written for auscult from Universal Robots' published DH table and link masses / centres of mass
  (docs/reference.md §7; UR "DH parameters for calculations of kinematics and dynamics"). No meshes: capsules
  stand in for the links. The tool, patient and sensors are added on top of this file with mujoco.MjSpec.

  Frames. The world frame is the UR `base` frame of the DH table. Each link body's frame is the DH frame i-1 turned by
  its joint angle about its z axis (so every joint sits at its body origin with axis 0 0 1), and each child body is
  placed at the rest of that DH transform, Tz(d_i)·Tx(a_i)·Rx(alpha_i):
      d = [0.1625, 0, 0, 0.1333, 0.0997, 0.0996] m,  a = [0, -0.425, -0.3922, 0, 0, 0] m,
      alpha = [pi/2, 0, 0, pi/2, -pi/2, 0] rad.
  `flange` is DH frame 6, i.e. tool0 (z out of the flange); `flange_site` marks its origin.

  Mass data. Masses as published. The published centres of mass c_i are in DH frame i; in these body frames they are
  [a_i, 0, d_i] + Rx(alpha_i)·c_i, the values in each <inertial pos>. Inertias are not published: each is a uniform
  solid cylinder of the link's mass about its centre of mass (axial m·r²/2, transverse m·(3r² + L²)/12) with the
  radius r and length L noted on the link, principal axes along the body axes.

  Servo. The UR joint servo is modelled as a stiff PD position servo per joint: `<joint>_pos` (position actuator,
  ctrl = desired angle, force kp·(q_d − q)) plus `<joint>_vel` (velocity actuator, ctrl = desired velocity, force
  kv·(qdot_d − qdot)), so a command (q_d, qdot_d) gives kp·(q_d − q) + kv·(qdot_d − qdot) with velocity feed-forward.
  The effort limit (150 N·m size-3 joints, 28 N·m wrists) clamps that sum, as the motor current limit does, through
  the joint's actuatorfrcrange. It is deliberately not a per-actuator forcerange: clamping each term separately lets the
  saturated damping term cancel the saturated position term, and the arm then crawls toward a large error at
  150/kv ≈ 0.06 rad/s. Steps above 150/kp ≈ 0.15 mrad (size 3) or 28/kp ≈ 0.5 mrad (wrists) saturate, so the setpoint
  stream must be smooth (the servoj model in front of this servo makes it so).
  Gravity is compensated on every moving body (gravcomp="1"), as the UR controller does, so the servo holds no load.

  Gains (tests/test_ur5e_model.py checks the resulting behaviour):
    size 3 (pan, lift, elbow): kp 1e6 N·m/rad, kv 2500 N·m·s/rad, armature 0.4 kg·m²
    size 1 (wrists):           kp 6e4 N·m/rad, kv 120 N·m·s/rad,  armature 0.04 kg·m²
  Stiffness: 10 N at the flange moves it ≤ 0.009 mm in any direction at the home pose (spec < 0.05 mm), so the contact
  compliance is the patient's. Damping: at the home pose the joint inertias (armature included) are 1.0–1.9 kg·m²
  (size 3) and 0.04–0.06 kg·m² (wrists), giving damping ratios 0.9–1.2 and natural frequencies of 700–1200 rad/s: a 0.1 mrad step
  settles to 2 % in ≤ 7 ms with ≤ 2 % overshoot. omega·dt ≤ 0.6 at dt = 0.5 ms keeps the explicitly integrated
  stiffness well inside its stability limit (2); implicitfast integrates the damping implicitly.
  Armature is the harmonic drive's reflected rotor inertia, ratio² × rotor inertia, with the ratio 1:101 assumed and
  rotor + wave generator ≈ 3.9e-5 kg·m² (size 3) / 3.9e-6 kg·m² (size 1): an order-of-magnitude estimate, not data.
  The servo is far faster than the real servoj; the command delay and lookahead smoothing that dominate the real
  response are modelled in front of it, not in it.
-->
<mujoco model="ur5e">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" integrator="implicitfast" gravity="0 0 -9.81"/>

  <default>
    <default class="ur5e">
      <!-- Link capsules are visual: the task's only contact is the stethoscope head on the skin. -->
      <geom type="capsule" contype="0" conaffinity="0" group="1" rgba="0.7 0.72 0.75 1"/>
      <joint axis="0 0 1"/>
      <default class="size3">
        <joint armature="0.4" range="-6.283185307179586 6.283185307179586" actuatorfrcrange="-150 150"/>
        <!-- A default class holds one actuator default, so position and velocity need a class each. -->
        <default class="size3_pos">
          <position kp="1e6" inheritrange="1"/>
        </default>
        <default class="size3_vel">
          <!-- ctrlrange: the 180 deg/s joint speed limit -->
          <velocity kv="2500" ctrlrange="-3.141592653589793 3.141592653589793"/>
        </default>
      </default>
      <default class="size1">
        <joint armature="0.04" range="-6.283185307179586 6.283185307179586" actuatorfrcrange="-28 28"/>
        <default class="size1_pos">
          <position kp="6e4" inheritrange="1"/>
        </default>
        <default class="size1_vel">
          <velocity kv="120" ctrlrange="-3.141592653589793 3.141592653589793"/>
        </default>
      </default>
    </default>
  </default>

  <worldbody>
    <geom name="base_geom" class="ur5e" type="cylinder" pos="0 0 0.045" size="0.075 0.045"/>
    <body name="shoulder_link" childclass="ur5e" gravcomp="1">
      <!-- cylinder r 0.06 m, L 0.15 m about z -->
      <inertial pos="0 -0.00193 0.13689" mass="3.761" diaginertia="0.01044 0.01044 0.00677"/>
      <joint name="shoulder_pan_joint" class="size3"/>
      <geom fromto="0 0 0.09 0 0 0.1625" size="0.06"/>
      <body name="upper_arm_link" pos="0 0 0.1625" euler="1.5707963267948966 0 0" gravcomp="1">
        <!-- cylinder r 0.06 m, L 0.425 m about x -->
        <inertial pos="-0.2125 0 0.11336" mass="8.058" diaginertia="0.0145 0.1285 0.1285"/>
        <joint name="shoulder_lift_joint" class="size3"/>
        <geom fromto="0 0 0 0 0 0.12" size="0.06"/>
        <geom fromto="0 0 0.12 -0.425 0 0.12" size="0.054"/>
        <geom fromto="-0.425 0 0.12 -0.425 0 0.03" size="0.05"/>
        <body name="forearm_link" pos="-0.425 0 0" gravcomp="1">
          <!-- cylinder r 0.04 m, L 0.392 m about x -->
          <inertial pos="-0.2422 0 0.0265" mass="2.846" diaginertia="0.002277 0.03758 0.03758"/>
          <!-- the ROS description limits the elbow to ±pi (its cable and self-collision) -->
          <joint name="elbow_joint" class="size3" range="-3.141592653589793 3.141592653589793"/>
          <geom fromto="0 0 0.025 -0.3922 0 0.025" size="0.04"/>
          <body name="wrist_1_link" pos="-0.3922 0 0" gravcomp="1">
            <!-- cylinder r 0.045 m, L 0.12 m about z -->
            <inertial pos="0 -0.01634 0.1315" mass="1.37" diaginertia="0.002338 0.002338 0.001387"/>
            <joint name="wrist_1_joint" class="size1"/>
            <geom fromto="0 0 0 0 0 0.1333" size="0.045"/>
            <body name="wrist_2_link" pos="0 0 0.1333" euler="1.5707963267948966 0 0" gravcomp="1">
              <!-- cylinder r 0.045 m, L 0.12 m about z -->
              <inertial pos="0 0.01634 0.0979" mass="1.3" diaginertia="0.002218 0.002218 0.001316"/>
              <joint name="wrist_2_joint" class="size1"/>
              <geom fromto="0 0 0 0 0 0.0997" size="0.045"/>
              <body name="wrist_3_link" pos="0 0 0.0997" euler="-1.5707963267948966 0 0" gravcomp="1">
                <!-- cylinder r 0.04 m, L 0.03 m about z -->
                <inertial pos="0 0 0.098441" mass="0.365" diaginertia="0.0001734 0.0001734 0.000292"/>
                <joint name="wrist_3_joint" class="size1"/>
                <geom fromto="0 0 0 0 0 0.085" size="0.04"/>
                <geom name="flange_geom" type="cylinder" pos="0 0 0.0921" size="0.0315 0.0075"/>
                <!-- DH frame 6 = tool0; no joint, so it moves rigidly with wrist_3_link. childclass "main": what
                     is attached here gets MuJoCo's defaults (colliding geoms), not the arm's visual-only ones. -->
                <body name="flange" pos="0 0 0.0996" childclass="main">
                  <site name="flange_site" size="0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="shoulder_pan_joint_pos" class="size3_pos" joint="shoulder_pan_joint"/>
    <position name="shoulder_lift_joint_pos" class="size3_pos" joint="shoulder_lift_joint"/>
    <position name="elbow_joint_pos" class="size3_pos" joint="elbow_joint"/>
    <position name="wrist_1_joint_pos" class="size1_pos" joint="wrist_1_joint"/>
    <position name="wrist_2_joint_pos" class="size1_pos" joint="wrist_2_joint"/>
    <position name="wrist_3_joint_pos" class="size1_pos" joint="wrist_3_joint"/>
    <velocity name="shoulder_pan_joint_vel" class="size3_vel" joint="shoulder_pan_joint"/>
    <velocity name="shoulder_lift_joint_vel" class="size3_vel" joint="shoulder_lift_joint"/>
    <velocity name="elbow_joint_vel" class="size3_vel" joint="elbow_joint"/>
    <velocity name="wrist_1_joint_vel" class="size1_vel" joint="wrist_1_joint"/>
    <velocity name="wrist_2_joint_vel" class="size1_vel" joint="wrist_2_joint"/>
    <velocity name="wrist_3_joint_vel" class="size1_vel" joint="wrist_3_joint"/>
  </actuator>
</mujoco>
