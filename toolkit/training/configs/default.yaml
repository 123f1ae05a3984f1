# Default training run (auscult train): the shipped policy's recipe, sized for a fresh 2-core CPU machine
# (~0.19 s per PPO iteration: the 1800 iterations took 5.7 min on an otherwise idle 2-core VM).
# A config file may list only the fields it changes. Units: steps are 2 ms control steps; noise is in units of the
# Δz bound (env.action_bound_m).

randomize: paper_robot     # preset (ideal, none, paper, paper_forces, paper_robot, narrow, wide) or a randomisation YAML
                           # path: the last stage, after the curriculum
num_envs: 64               # parallel MuJoCo worlds (per GPU process under torchrun)
num_steps_per_env: 32      # control steps per world per iteration (64 ms)
max_iterations: 1800       # PPO iterations, curriculum included; a resumed run continues up to this
save_interval: 50          # iterations between checkpoints (a final one is always written)
average_checkpoints: 1     # the bundle's actor: the mean of this many latest checkpoints' weights (1: the last)
seed: 0
device: cpu                # cpu | cuda | cuda:N
torch_threads: 1           # torch CPU threads; more fight the MuJoCo worlds for the cores
curriculum:                # stages before `randomize`: the tracking is learnt on the paper's patient first, then the
  - {randomize: paper_forces, iterations: 1400}   # tool, placement and servo terms are added. Measured (seed 0,
                           # paper scenario at 35 ms, 0.3 N): from scratch on `wide` 14 % in band after 900
                           # iterations; `paper` 87 % after 1450; `narrow` after 1500 of `paper` 62-77 %; `wide`
                           # after 1000 `paper` + 500 `narrow` fell from 80 % to 26 % in 1000 iterations. The
                           # `paper_robot` stage lifts the `wide` grid from 35.9 % to 53.9 % and holds a 20 deg
                           # tilted chest (docs/training.md, Curriculum)

actor:
  hidden_dims: [64, 64]    # 128 x 128 scored within ~2 points of this on every grid with a 2.9x larger ONNX (100 KB)
  activation: elu
  obs_normalization: true
  obs_normalization_eps: 1.0e-6   # rsl-rl's 0.01 would flatten the metre-valued terms (Pz, Δz history)
  init_noise_std: 0.2      # small: exploration noise in Δz integrates into position
  min_noise_std: 0.05      # floor: a collapsing std drags the adaptive learning rate to zero
  output_init_gain: 0.01   # the untrained policy commands ~0 (a default init drifts at ~50 mm/s)
  output_decay: 0.0        # no pull toward zero: only a residual policy has a base to anchor to
critic:                    # privileged: sees the actor observation plus simulation truth
  hidden_dims: [128, 128]
  activation: elu
  obs_normalization: true
  obs_normalization_eps: 1.0e-6

ppo:
  learning_rate: 0.001
  schedule: adaptive
  desired_kl: 0.01
  num_learning_epochs: 5
  num_mini_batches: 4
  clip_param: 0.2
  gamma: 0.995             # per 2 ms step: a ~0.4 s horizon
  lam: 0.98                # credit must reach past the ~35 ms servo delay
  value_loss_coef: 1.0
  entropy_coef: 0.0        # no entropy bonus: it would keep the Δz noise wide
  max_grad_norm: 1.0
  use_clipped_value_loss: true

env: {}                    # EnvConfig fields to change (toolkit/env_config.py, each with its unit); {} keeps its defaults
