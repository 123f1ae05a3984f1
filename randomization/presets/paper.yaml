# paper: the `none` scenario (Zhang et al., Sensors 2023, with the UR5e's 35 ms command delay) plus a real wrist
# sensor's white noise. Everything is pinned; only the F/T noise differs from `none`.

# chest surface
stiffness_n_per_m: 3800           # N/m, paper training scenario
skin_damping_n_s_per_m: 20        # N·s/m, assumption (no sourced in-vivo value)
# breathing and heartbeat
period_s: 4.0                     # s, paper: 2000 samples at 500 Hz
period_variability: 0.0           # fraction of period (std)
amplitude_m: 0.01                 # m, paper: ±1 cm
amplitude_variability: 0.0        # fraction of amplitude (std)
inhale_fraction: 0.5              # fraction of a breath, paper's symmetric sinusoid
heartbeat_amplitude_m: 0.0        # m, no heartbeat
heartbeat_rate_hz: 1.2            # Hz, unused at zero amplitude; 72 bpm (assumption)
# force/torque sensor
ft_force_noise_n: 0.3             # N (std per axis), filtered wrist sensor (assumption; FORGE uses 1.0 N)
ft_torque_noise_nm: 0.01          # N·m (std per axis), assumption scaled with the force noise
ft_bias_n: 0.0                    # N, perfect zeroing
ft_drift_n_per_s: 0.0             # N/s
ft_bandwidth_hz: 250              # Hz, first-order low-pass cutoff (assumption)
# timing and servo
obs_latency_s: 0.002              # s, one 500 Hz cycle (assumption)
command_latency_s: 0.035          # s, UR servoj delay ≈ 34–35 ms (UR driver issues #86, #1311)
command_latency_jitter_s: 0.0     # s
servo_dead_time_fraction: 0.14285714285714285  # fraction of the latency, 5 ms of 35 ms: the one member before the family
servo_second_order_share: 0.0     # probability, first-order smoothing only
servo_damping_ratio: 0.7          # ζ of the second-order form (unused while its share is 0)
servo_gain_scale: 1.0             # ×, nominal servo gains
tool_mass_kg: 0.2                 # kg, stethoscope and holder (assumption)
# placement and contact
surface_offset_m: 0.0             # m, probe exactly over the target
surface_tilt_deg: 0.0             # deg, surface normal along the tool axis
surface_friction: 0.5             # –, Coulomb coefficient (assumption)
surface_tangential_amplitude_m: 0.0  # m, surface moves only along its normal
mount_stiffness_n_per_m: 400      # N/m, only with the spring mount fitted (assumption)
# task
desired_force_n: 5.0              # N, paper
