# For an arm nobody measured: `pi_feedforward` finding the command path's latency while it tracks, and fitting the
# patient's stiffness when the loop rings, the feed-forward's lead ramped in after each hand-over (docs/evaluation.md,
# "latency identification"), and 30 % of its extrapolation's curvature taken off. Every other field, and every other
# baseline, is its designed value.
# `auscult deploy --controller pi_feedforward --baselines identifying`,
# `auscult eval --grid servo --controllers pi_feedforward --baselines identifying`.
description: pi_feedforward with its online latency identification, stiffness adaptation, prediction ramp and 0.7 of the curvature (designed otherwise)
baselines:
  pi_feedforward:
    params:
      latency_identification_s: 2.0   # s of tracking the latency is aligned over
      stiffness_adaptation_s: 0.5     # s, forgetting time of the stiffness fit
      prediction_ramp_s: 1.0          # s after each hand-over over which the feed-forward's lead comes in
      curvature_share: 0.7            # -, of the quadratic's curvature extrapolated (wide 19.1 % where 1 held 14.5 %)
