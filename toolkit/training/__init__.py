"""Training: rsl-rl PPO on the batched auscultation env, run directories, and the deployable policy bundle.

`config` (TrainConfig and its rsl-rl mapping), `train` (train/resume a run), `export` (write a policy bundle, which
`auscult.controllers.bundle` reads). Nothing is imported here, so that importing a submodule pulls in no torch it
does not need.
"""
