"""Training: rsl-rl PPO on the batched auscultation env, run directories, and the deployable policy bundle.

`config` (TrainConfig and its rsl-rl mapping), `train` (train/resume a run), `bundle` (export and load a policy
bundle). Nothing is imported here so that `auscult.training.bundle.load_bundle` stays free of torch.
"""
