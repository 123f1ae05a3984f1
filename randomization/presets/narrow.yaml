# narrow: modest ranges around `paper` (Zhang et al., Sensors 2023 nominal scenario, 35 ms UR5e command delay, noisy
# wrist sensor): one patient and one robot, imperfectly identified. Ranges are assumptions unless a source is given.

# chest surface
stiffness_n_per_m: {min: 3000, max: 4600, distribution: log_uniform}  # N/m, ±20 % around the paper's 3800
skin_damping_n_s_per_m: {min: 15, max: 25}        # N·s/m, ±25 % around 20 (assumption)
# breathing and heartbeat
period_s: {min: 3.5, max: 4.5}                    # s, around the paper's 4 s (13–17 breaths/min)
period_variability: {min: 0.0, max: 0.05}         # fraction of period (std), well under Tobin's ~21 %
amplitude_m: {min: 0.008, max: 0.012}             # m, around the paper's ±1 cm
amplitude_variability: {min: 0.0, max: 0.1}       # fraction of amplitude (std), well under Tobin's ~33 %
inhale_fraction: {min: 0.4, max: 0.5}             # fraction of a breath, sinusoid to mildly asymmetric
heartbeat_amplitude_m: {min: 0.0, max: 0.0005}    # m, low end of 0.2–2 mm cardiac motion
heartbeat_rate_hz: {min: 1.0, max: 1.5}           # Hz, 60–90 bpm
# force/torque sensor
ft_force_noise_n: {min: 0.1, max: 0.5}            # N (std per axis), around paper's 0.3
ft_torque_noise_nm: {min: 0.005, max: 0.02}       # N·m (std per axis), around paper's 0.01
ft_bias_n: {min: -0.2, max: 0.2}                  # N, residual after zeroing (assumption)
ft_drift_n_per_s: {min: -0.01, max: 0.01}         # N/s (assumption)
ft_bandwidth_hz: {min: 200, max: 300}             # Hz, around 250 (assumption)
# timing and servo
obs_latency_s: {min: 0.001, max: 0.003}           # s, around one 500 Hz cycle
command_latency_s: {min: 0.030, max: 0.040}       # s, around UR servoj ≈ 35 ms
command_latency_jitter_s: {min: 0.0, max: 0.002}  # s, up to one control cycle (assumption)
servo_dead_time_fraction: {min: 0.1, max: 1.0}    # fraction of the latency: mostly smoothing to all dead time
servo_second_order_share: {min: 0.0, max: 0.5}    # probability of the second-order (overshooting) form: 1 in 4 (assumption)
servo_damping_ratio: {min: 0.5, max: 1.0}         # ζ, 16 % to no step overshoot (assumption)
servo_gain_scale: {min: 0.9, max: 1.1}            # ×, ±10 % (assumption)
tool_mass_kg: {min: 0.18, max: 0.22}              # kg, ±10 % around 0.2 (assumption)
# placement and contact
surface_offset_m: {min: 0.0, max: 0.005}          # m, up to 5 mm placement error (assumption)
surface_tilt_deg: {min: 0.0, max: 5.0}            # deg (assumption)
surface_friction: {min: 0.4, max: 0.7}            # –, inside FORGE's 0.25–1.25
surface_tangential_amplitude_m: {min: 0.0, max: 0.001}  # m (assumption)
mount_stiffness_n_per_m: {min: 350, max: 450}     # N/m, ±12.5 % around 400 (assumption)
# task
desired_force_n: {min: 4.5, max: 5.5}             # N, around the paper's 5 N
