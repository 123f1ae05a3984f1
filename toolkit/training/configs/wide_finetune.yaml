# The shipped policy's second run: `wide` on top of a run of the defaults (paper_forces → paper_robot), warm-started
# from that run's last checkpoint with the arm's command latency as a new input:
#   auscult train --run-dir runs/robot
#   auscult train --randomize wide --config toolkit/training/configs/wide_finetune.yaml --init-from runs/robot
# Every field not listed here is default.yaml's.
randomize: wide            # the last stage: every `wide` range
curriculum: []             # what the earlier stages teach comes with the warm start
num_envs: 256              # more worlds per iteration: an episode is 6000 steps, so 64 worlds x 32 steps held the
num_steps_per_env: 16      # same 64 draws of `wide` for ~190 updates in a row (measured: 32.6 % -> 46.1 % on the
                           # `wide` grid, docs/training.md)
max_iterations: 600
env:
  observe_command_latency: true   # the robot description's control.command_latency_s at deploy (s)
