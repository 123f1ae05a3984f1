# Experiment (not the shipped recipe): a residual policy on PI + predictive feed-forward, trained across the
# servo-model family from its first iteration. The network's Δz is a correction added to the `pi_feedforward`
# baseline's (designed parameters, told each world's drawn latency, as in evaluation), so the untrained policy is
# the baseline, which holds 95-100 % in every calibrated `servo` cell. Measured per seed and checkpoint in
# docs/training.md ("A residual policy across the servo family", recipe C): on the stiffness-adapting base every
# seed holds the paper grid (99.3-99.8 %), but none holds every servo cell >= 90 %.
#   auscult train --config toolkit/training/configs/residual.yaml --run-dir runs/residual
# Every field not listed here is default.yaml's.
randomize: paper_robot     # the paper grid's patients on a real robot, across the servo family and latency
ranges:
  stiffness_n_per_m: {min: 1500, max: 5000, distribution: log_uniform}   # N/m: the paper grid's softest, which the base holds with its stiffness adaptation
  period_s: {min: 3.0, max: 5.0}                                         # s
  command_latency_s: {min: 0.02, max: 0.06}                              # s, the servo grid's latencies
  servo_dead_time_fraction: {min: 0.1, max: 1.0}                         # mostly smoothing to all dead time
  servo_second_order_share: 0.25                                         # a quarter of the worlds overshoot
  servo_damping_ratio: {min: 0.5, max: 1.0}                              # ζ
curriculum: []
num_envs: 128
num_steps_per_env: 16
max_iterations: 700
actor_frozen_iterations: 100   # the critic learns first: without it the first updates took the policy far from its base
actor:
  init_noise_std: 0.05     # in units of the Δz bound: exploration on top of a baseline that already tracks
  min_noise_std: 0.02
env:
  observe_command_latency: true   # the robot description's control.command_latency_s at deploy (s)
  residual: {controller: pi_feedforward, authority: 0.25,   # a quarter of the Δz bound: at 1.0 the runs wandered more
             params: {stiffness_adaptation_s: 0.5}}         # s: the base fits the patient's stiffness when it rings
