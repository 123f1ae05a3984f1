# UR5e robot description for auscult. Edit this file, not code: the simulation, the IK and the ROS 2 runtime read
# every name, limit and frame from here (auscult.robots.load_robot("ur5e") validates it).
# Facts and their sources: docs/reference.md §7.
name: ur5e
mjcf_file: ur5e.xml  # relative to this file; arm only (tool, patient and sensors are added in code)

dh:
  source: "Universal Robots, 'DH parameters for calculations of kinematics and dynamics' (UR5e); standard DH"
  d_m: [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996]
  a_m: [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0]
  alpha_rad: [1.5707963267948966, 0.0, 0.0, 1.5707963267948966, -1.5707963267948966, 0.0]

# In the ROS driver's controller order: the order of /forward_{position,velocity}_controller/commands.
# /joint_states uses its own order (alphabetical in practice): always map by name.
# Limits: UR5e data sheet ±360°, 180°/s; the ROS description limits the elbow to ±180°. Effort 150 / 28 N·m.
joints:
  - {name: shoulder_pan_joint, position_limits_rad: [-6.283185307179586, 6.283185307179586],
     velocity_limit_rad_per_s: 3.141592653589793, effort_limit_n_m: 150.0}
  - {name: shoulder_lift_joint, position_limits_rad: [-6.283185307179586, 6.283185307179586],
     velocity_limit_rad_per_s: 3.141592653589793, effort_limit_n_m: 150.0}
  - {name: elbow_joint, position_limits_rad: [-3.141592653589793, 3.141592653589793],
     velocity_limit_rad_per_s: 3.141592653589793, effort_limit_n_m: 150.0}
  - {name: wrist_1_joint, position_limits_rad: [-6.283185307179586, 6.283185307179586],
     velocity_limit_rad_per_s: 3.141592653589793, effort_limit_n_m: 28.0}
  - {name: wrist_2_joint, position_limits_rad: [-6.283185307179586, 6.283185307179586],
     velocity_limit_rad_per_s: 3.141592653589793, effort_limit_n_m: 28.0}
  - {name: wrist_3_joint, position_limits_rad: [-6.283185307179586, 6.283185307179586],
     velocity_limit_rad_per_s: 3.141592653589793, effort_limit_n_m: 28.0}

# Elbow up (elbow 0.58 m above the base), wrist_2 at -90° (far from the wrist singularity), elbow bent 122° (far from
# the elbow singularity), wrist centre 0.40 m off the base axis (far from the shoulder singularity); smallest singular
# value of the geometric Jacobian 0.23. Flange (tool0) at (-0.40, 0.00, 0.35) m in base, its z axis straight down,
# its x axis along base +y. Solved with auscult.kinematics.solve_ik; 9 decimals keep the z axis within 1e-9 rad of
# vertical.
home_joint_positions_rad: [-0.339748522, -1.792521697, 2.123616397, -1.901891027, -1.570796327, -0.339748522]

# Nominal chest-surface point straight below the home flange: home flange z (0.35) − tool length (0.10)
# − head radius (0.02) − approach clearance (0.02) = 0.21 m.
auscultation_site_m: [-0.40, 0.0, 0.21]

frames:
  base_frame: base  # = DH base frame = the MuJoCo world frame
  tool_frame: tool0  # = DH flange frame = MuJoCo body `flange`
  ft_frame: tool0_controller  # frame of the driver's wrench topic

tool:
  head_radius_m: 0.02  # stethoscope chest piece
  length_m: 0.10  # flange → head centre, along tool0 z
  mass_kg: 0.2  # assumption: a chest piece on a light printed holder; not measured
  spring_mount:  # optional passive series spring between flange and head (docs/architecture.md, simulation model)
    fitted: false
    stiffness_n_per_m: 400.0
    travel_m: 0.028
    end_of_travel_switch_m: 0.026  # the switch closes 2 mm before the stop: 10.4 N of spring force at 400 N/m
    switch_input_pin: 16  # tool digital input 0 (the tool connector's M8 plug)
    switch_input_at_end_of_travel: false  # normally closed: the input drops at end of travel or on a broken wire

ros2:  # Universal_Robots_ROS2_Driver, jazzy branch
  controllers:
    position: forward_position_controller
    velocity: forward_velocity_controller
  topics:
    joint_states: {name: /joint_states, type: sensor_msgs/msg/JointState}
    wrench: {name: /force_torque_sensor_broadcaster/wrench, type: geometry_msgs/msg/WrenchStamped}
    tcp_pose: {name: /tcp_pose_broadcaster/pose, type: geometry_msgs/msg/PoseStamped}
    position_commands: {name: /forward_position_controller/commands, type: std_msgs/msg/Float64MultiArray}
    velocity_commands: {name: /forward_velocity_controller/commands, type: std_msgs/msg/Float64MultiArray}
    speed_scaling: {name: /speed_scaling_state_broadcaster/speed_scaling, type: std_msgs/msg/Float64}
    robot_program_running: {name: /io_and_status_controller/robot_program_running, type: std_msgs/msg/Bool,
                            durability: transient_local}
    io_states: {name: /io_and_status_controller/io_states, type: ur_msgs/msg/IOStates}  # every control cycle
  services:
    zero_ftsensor: {name: /io_and_status_controller/zero_ftsensor, type: std_srvs/srv/Trigger}
    switch_controller: {name: /controller_manager/switch_controller, type: controller_manager_msgs/srv/SwitchController}
    power_on: {name: /dashboard_client/power_on, type: std_srvs/srv/Trigger}
    brake_release: {name: /dashboard_client/brake_release, type: std_srvs/srv/Trigger}
    play: {name: /dashboard_client/play, type: std_srvs/srv/Trigger}
    stop: {name: /dashboard_client/stop, type: std_srvs/srv/Trigger}

control:
  rate_hz: 500.0  # e-Series controller cycle
  servoj:  # the driver's URScript servoj settings for joint streaming (driver defaults)
    gain: 2000.0  # allowed 100–3000
    lookahead_time_s: 0.03  # allowed 0.03–0.2
    receive_timeout_s: 0.04  # robot_receive_timeout
  command_latency_s: 0.035
  command_latency_source: >-
    ≈35 ms from forward_position_controller command to /joint_states on a UR5 CB3 (Universal_Robots_ROS2_Driver
    issue #1311); ≈34 ms command-to-motion with servoj lookahead 0.03 s on a UR10e (Universal_Robots_Client_Library
    issue #86)
  state_latency_s: 0.002  # s; assumption: one 500 Hz cycle from the controller's RTDE state to /joint_states
  servo_model:  # how servoj splits command_latency_s (auscult.sim.servo_stream; randomization/README.md)
    dead_time_s: 0.005  # s; the rest (30 ms) is servoj's smoothing
    form: first_order  # first_order | second_order
    damping_ratio: 0.7  # ζ of the second-order form (unused by first_order)
    servoj_gain: 2000.0  # the servoj settings this member applies to: must be control.servoj's
    servoj_lookahead_time_s: 0.03
    source: >-
      assumption fitted to the figures above: 4-6 ms command-to-motion with the servo call removed (Client Library
      issue #86), the rest the 0.03 s lookahead; the split inside servoj is not published
