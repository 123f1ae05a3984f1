# The shipped policy's recipe (recipe N in docs/training.md, since 2026-12-25): recipe K trained on heartbeats. K's
# ranges plus the heartbeat `wide` draws (its amplitude log-uniform, so that answering a heartbeat that is not there
# costs reward), twice K's correction reach, a stronger pull back to the base, and 400 ms of force-error and Δz
# history (a heartbeat's period is 0.5-1 s). The shipped bundle is seed 0 continued for 351 iterations (below).
# Measured at 1051 iterations, seeds 0, 1, 2: every `servo` cell >= 99.3 / 99.9 / 96.3 % in both modes; `wide`
# +5.0, +1.1, +6.4 points against the wide-tuned PI + FF, paired; seed 0 `paper` 99.9 %, `sensitivity` 95.8 %.
# Seeds 3, 4 of these two commands: `servo` >= 98.3 / 97.8 %, `wide` +6.2 / +4.6, `paper` 97.6 / 81.8 %.
# At 700 every seed holds `servo` within 1.5 points of PI + FF but `wide` scatters (-1.0 to +4.5); at 1400 seed 0
# falls to 79.9 % in a `servo` cell.
#   auscult train --config toolkit/training/configs/residual_heartbeat.yaml --run-dir runs/residual_heartbeat --seed 0
#   auscult train --resume runs/residual_heartbeat --iterations 351
# Every field not listed here is default.yaml's.
randomize: paper_robot     # the paper grid's patients on a real robot, across the servo family and latency
ranges:
  stiffness_n_per_m: {min: 1500, max: 5000, distribution: log_uniform}   # N/m
  period_s: {min: 3.0, max: 5.0}                                         # s
  command_latency_s: {min: 0.02, max: 0.06}                              # s, the servo grid's latencies
  servo_dead_time_fraction: {min: 0.1, max: 1.0}                         # mostly smoothing to all dead time
  servo_second_order_share: 0.25                                         # a quarter of the worlds overshoot
  servo_damping_ratio: {min: 0.5, max: 1.0}                              # ζ
  heartbeat_amplitude_m: {min: 0.00003, max: 0.0015, distribution: log_uniform}   # m: a third of the worlds below 0.13 mm
  heartbeat_rate_hz: {min: 1.0, max: 2.0}                                # Hz, as `wide` draws it
curriculum: []
num_envs: 128
num_steps_per_env: 16
max_iterations: 700
actor_frozen_iterations: 100   # the critic learns first
actor:
  init_noise_std: 0.05     # in units of the Δz bound: exploration on top of a baseline that already tracks
  min_noise_std: 0.02
  output_init_gain: 0.0    # the untrained policy is its base exactly
  output_decay: 60         # per unit of learning rate; at 45 and 30 recipe L missed `servo` bars
env:
  observe_command_latency: true   # the robot description's control.command_latency_s at deploy (s)
  history_stride: 8               # 400 ms of force-error and Δz history (25 samples, 16 ms apart)
  residual: {controller: pi_feedforward,
             authority: 0.5,                   # -, of the Δz bound: twice K's reach (recipe L)
             leak_s: 1.0,                      # s, the correction's displacement decays back over it
             params: {latency_identification_s: 2.0,   # s of tracking the latency is aligned over
                      stiffness_adaptation_s: 0.5,     # s, forgetting time of the stiffness fit
                      prediction_ramp_s: 1.0,          # s after the hand-over over which the feed-forward comes in
                      curvature_share: 0.7}}           # -, of the fit's curvature extrapolated
