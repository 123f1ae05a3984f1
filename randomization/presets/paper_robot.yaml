# paper_robot: the paper's patient (3800 N/m, 4 s, ±1 cm; desired force 3-7 N as `paper_forces`) on a real robot:
# `wide`'s ranges for the terms of the tool, its placement on the chest, the servo and the sensor noise. Left at
# `paper`: the patient's stiffness and breathing and the command latency, and the F/T bias and drift (no controller
# can see them in the force it regulates; training on them only adds noise to the reward). Why this preset exists:
# a policy trained on `paper_forces` never saw the lateral forces and torques a tilted chest gives, and at 10-20 deg
# of tilt it pushed 0.2-2.3 N too hard (`auscult eval --grid sensitivity`).

# chest surface
stiffness_n_per_m: 3800           # N/m, paper training scenario
skin_damping_n_s_per_m: {min: 5, max: 50, distribution: log_uniform}  # N·s/m, a decade (assumption)  (as wide)
# breathing and heartbeat
period_s: 4.0                     # s, paper: 2000 samples at 500 Hz
period_variability: 0.0           # fraction of period (std)
amplitude_m: 0.01                 # m, paper: ±1 cm
amplitude_variability: 0.0        # fraction of amplitude (std)
inhale_fraction: 0.5              # fraction of a breath, paper's symmetric sinusoid
heartbeat_amplitude_m: 0.0        # m, no heartbeat
heartbeat_rate_hz: 1.2            # Hz, unused at zero amplitude; 72 bpm (assumption)
# force/torque sensor
ft_force_noise_n: {min: 0.0, max: 1.0}            # N (std per axis), up to FORGE's 1.0 N  (as wide)
ft_torque_noise_nm: {min: 0.0, max: 0.03}         # N·m (std per axis), scaled with the force noise (assumption)  (as wide)
ft_bias_n: 0.0                    # N, perfect zeroing
ft_drift_n_per_s: 0.0             # N/s
ft_bandwidth_hz: {min: 100, max: 500}             # Hz (assumption)  (as wide)
# timing and servo
obs_latency_s: {min: 0.0, max: 0.004}             # s, up to two 500 Hz cycles  (as wide)
command_latency_s: 0.035          # s, UR servoj delay ≈ 34–35 ms (UR driver issues #86, #1311)
command_latency_jitter_s: {min: 0.0, max: 0.004}  # s, up to two control cycles (assumption)  (as wide)
servo_dead_time_fraction: 0.14285714285714285  # fraction of the latency, 5 ms of 35 ms: the one member before the family
servo_second_order_share: 0.0     # probability, first-order smoothing only
servo_damping_ratio: 0.7          # ζ of the second-order form (unused while its share is 0)
servo_gain_scale: {min: 0.8, max: 1.3}            # ×, walk-these-ways Kp ×0.8–1.3  (as wide)
tool_mass_kg: {min: 0.15, max: 0.3}               # kg, different stethoscopes and holders (assumption)  (as wide)
# placement and contact
surface_offset_m: {min: 0.0, max: 0.01}           # m, up to 1 cm placement error (assumption)  (as wide)
surface_tilt_deg: {min: 0.0, max: 20.0}           # deg, curved chest (assumption)  (as wide)
surface_friction: {min: 0.3, max: 1.0}            # –, inside FORGE's 0.25–1.25  (as wide)
surface_tangential_amplitude_m: {min: 0.0, max: 0.002}  # m (assumption)  (as wide)
mount_stiffness_n_per_m: 400      # N/m, only with the spring mount fitted (assumption)
# task
desired_force_n: {min: 3.0, max: 7.0}             # N, around the paper's 5 N (as wide)
