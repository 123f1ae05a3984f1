# wide: broad sim-to-real randomisation covering many patients, sensors and servo tunings. Centred on the paper's
# scenario (Zhang et al., Sensors 2023) with the UR5e's 35 ms command delay inside its range.

# chest surface
stiffness_n_per_m: {min: 1500, max: 8000, distribution: log_uniform}  # N/m, past the paper's 1500–5000 test range
skin_damping_n_s_per_m: {min: 5, max: 50, distribution: log_uniform}  # N·s/m, a decade (assumption)
# breathing and heartbeat
period_s: {min: 2.0, max: 6.0}                    # s, 10–30 breaths/min: adults to school-age children
period_variability: {min: 0.0, max: 0.2}          # fraction of period (std), Tobin et al. 1988 ~21 %
amplitude_m: {min: 0.002, max: 0.015}             # m, quiet 3–5 mm to deep breathing
amplitude_variability: {min: 0.0, max: 0.3}       # fraction of amplitude (std), Tobin et al. 1988 ~33 %
inhale_fraction: {min: 0.33, max: 0.5}            # fraction of a breath, quiet breathing 0.33–0.4 to the sinusoid
heartbeat_amplitude_m: {min: 0.0, max: 0.0015}    # m, cardiac motion ~0.2–2 mm
heartbeat_rate_hz: {min: 1.0, max: 2.0}           # Hz, 60–120 bpm
# force/torque sensor
ft_force_noise_n: {min: 0.0, max: 1.0}            # N (std per axis), up to FORGE's 1.0 N
ft_torque_noise_nm: {min: 0.0, max: 0.03}         # N·m (std per axis), scaled with the force noise (assumption)
ft_bias_n: {min: -0.5, max: 0.5}                  # N, residual after zeroing (assumption)
ft_drift_n_per_s: {min: -0.05, max: 0.05}         # N/s (assumption)
ft_bandwidth_hz: {min: 100, max: 500}             # Hz (assumption)
# timing and servo
obs_latency_s: {min: 0.0, max: 0.004}             # s, up to two 500 Hz cycles
command_latency_s: {min: 0.020, max: 0.060}       # s, around UR servoj ≈ 35 ms, lookahead 0.03 s and up
command_latency_jitter_s: {min: 0.0, max: 0.004}  # s, up to two control cycles (assumption)
servo_dead_time_fraction: {min: 0.1, max: 1.0}    # fraction of the latency: mostly smoothing to all dead time
servo_second_order_share: {min: 0.0, max: 0.5}    # probability of the second-order (overshooting) form: 1 in 4 (assumption)
servo_damping_ratio: {min: 0.5, max: 1.0}         # ζ, 16 % to no step overshoot (assumption)
servo_gain_scale: {min: 0.8, max: 1.3}            # ×, walk-these-ways Kp ×0.8–1.3
tool_mass_kg: {min: 0.15, max: 0.3}               # kg, different stethoscopes and holders (assumption)
# placement and contact
surface_offset_m: {min: 0.0, max: 0.01}           # m, up to 1 cm placement error (assumption)
surface_tilt_deg: {min: 0.0, max: 20.0}           # deg, curved chest (assumption)
surface_friction: {min: 0.3, max: 1.0}            # –, inside FORGE's 0.25–1.25
surface_tangential_amplitude_m: {min: 0.0, max: 0.002}  # m (assumption)
mount_stiffness_n_per_m: {min: 300, max: 500}     # N/m, ±25 % around 400 (assumption)
# task
desired_force_n: {min: 3.0, max: 7.0}             # N, around the paper's 5 N
