# For an arm nobody measured: `pi_feedforward` finding the command path's latency while it tracks, and fitting the
# patient's stiffness when the loop rings (docs/evaluation.md, "latency identification"). Every other field, and every
# other baseline, is its designed value. `auscult deploy --controller pi_feedforward --baselines identifying`,
# `auscult eval --grid servo --controllers pi_feedforward --baselines identifying`.
description: pi_feedforward with its online latency identification and stiffness adaptation (designed otherwise)
baselines:
  pi_feedforward:
    params:
      latency_identification_s: 2.0   # s of tracking the latency is aligned over
      stiffness_adaptation_s: 0.5     # s, forgetting time of the stiffness fit
