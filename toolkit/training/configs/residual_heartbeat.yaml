# The shipped policy's recipe (recipe N averaged in docs/training.md, since 2026-12-25): recipe K trained on
# heartbeats. K's ranges plus the heartbeat `wide` draws (its amplitude log-uniform, so that answering a heartbeat
# that is not there costs reward), twice K's correction reach, a stronger pull back to the base, 400 ms of
# force-error and Δz history (a heartbeat's period is 0.5-1 s), and a bundle whose actor is the mean of the last five
# checkpoints' weights (850-1050 after the continuation below). The shipped bundle is seed 0 continued for 351
# iterations.
# Measured at 1051 iterations, seeds 0-4: every `servo` cell >= 99.2 % in both modes and no cell more than 0.2
# points below PI + FF; `paper` 96.9-100 %; `sensitivity` 95.7-96.3 %; `wide` +3.5 to +6.1 points against the
# wide-tuned PI + FF, paired. The last checkpoint alone (recipe N, average_checkpoints 1) scattered: `servo` down to
# 96.3 %, `paper` 81.8-100 %, `wide` +1.1 to +6.4.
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
average_checkpoints: 5     # the bundle: the mean of the last five checkpoints' actor weights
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
