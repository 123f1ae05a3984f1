# Recipe K in docs/training.md, the shipped policy's recipe from 2026-12-24 to 12-25 (recipe N averaged, residual_heartbeat.yaml, is now): a residual on the identifying `pi_feedforward`
# (latency identification, stiffness adaptation, prediction ramp, curvature share: the shipped `--baselines
# identifying` file's parameters), its correction's last layer starting at exactly 0 and pulled back toward 0
# after every update (`actor.output_decay`, auscult.training.anchor), and the displacement the correction puts into the arm leaking
# back over 1 s (`residual.leak_s`, auscult.action_filter.CorrectionLeak), so that it cannot hold a force offset.
# Its base extrapolates 0.7 of the fitted curvature (`curvature_share`). Seeds 0, 1, 2 held every `servo` cell
# >= 98.3 % in both modes and `sensitivity` >= 95.1 %; the paper grid at 93.7 / 97.3 / 100.0 %; `wide` 21.6 %
# (seed 2), level with the best baseline.
#   auscult train --config toolkit/training/configs/residual_anchored.yaml --run-dir runs/residual_anchored --seed 2
# Every field not listed here is default.yaml's.
randomize: paper_robot     # the paper grid's patients on a real robot, across the servo family and latency
ranges:
  stiffness_n_per_m: {min: 1500, max: 5000, distribution: log_uniform}   # N/m
  period_s: {min: 3.0, max: 5.0}                                         # s
  command_latency_s: {min: 0.02, max: 0.06}                              # s, the servo grid's latencies
  servo_dead_time_fraction: {min: 0.1, max: 1.0}                         # mostly smoothing to all dead time
  servo_second_order_share: 0.25                                         # a quarter of the worlds overshoot
  servo_damping_ratio: {min: 0.5, max: 1.0}                              # ζ
curriculum: []
num_envs: 128
num_steps_per_env: 16
max_iterations: 700
actor_frozen_iterations: 100   # the critic learns first
actor:
  init_noise_std: 0.05     # in units of the Δz bound: exploration on top of a baseline that already tracks
  min_noise_std: 0.02
  output_init_gain: 0.0    # the untrained policy is its base exactly
  output_decay: 30         # per unit of learning rate; at 100 seed 0 ended further from the base (docs/training.md)
env:
  observe_command_latency: true   # the robot description's control.command_latency_s at deploy (s)
  residual: {controller: pi_feedforward, authority: 0.25,
             leak_s: 1.0,                      # s, the correction's displacement decays back over it
             params: {latency_identification_s: 2.0,   # s of tracking the latency is aligned over
                      stiffness_adaptation_s: 0.5,     # s, forgetting time of the stiffness fit
                      prediction_ramp_s: 1.0,          # s after the hand-over over which the feed-forward comes in
                      curvature_share: 0.7}}           # -, of the fit's curvature extrapolated
