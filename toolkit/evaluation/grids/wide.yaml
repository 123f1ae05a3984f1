# wide: stiffness × period × amplitude × F/T noise × latency across the `wide` randomisation preset's ranges, every
# other wide term (tilt, friction, bias, drift, tool mass, servo gains, desired force, ...) drawn per seed and
# scenario (156 draws; with one draw per seed every scenario met the same two patients' other terms), plus
# realism the sinusoid lacks: asymmetric breathing, heartbeat ripple, breath-to-breath variability, a stiffness step
# mid-episode and the spring mount.
description: "wide preset: stiffness × period × amplitude × noise × latency, plus waveform and stiffness events"
base: wide
cycles: 3
seeds: [2000, 2001]
draws: per_scenario              # each scenario its own draws of the terms it leaves random
baselines: ../configs/baselines_wide.yaml  # tuned on 24 random draws of `wide`, the shipped policy's last stage
axes:
  stiffness: [1500, 3800, 8000]   # N/m, the wide preset's ends and the paper's nominal
  period: [2, 4, 6]               # s, 10–30 breaths/min
  amplitude: [0.005, 0.015]       # m, quiet to deep breathing
  noise: [0.3, 1.0]               # N, a good external sensor to FORGE's 1.0 N
  latency: [0.02, 0.06]           # s, the wide preset's ends around the UR5e's 35 ms
scenarios:
  - name: asymmetric breathing
    values: {stiffness: 3800, period: 4, amplitude: 0.01, noise: 0.3, latency: 0.035, inhale_fraction: 0.33}
  - name: heartbeat ripple
    values: {stiffness: 3800, period: 4, amplitude: 0.01, noise: 0.3, latency: 0.035,
             heartbeat_amplitude_m: 0.0015, heartbeat_rate_hz: 1.5}
  - name: variable breathing
    values: {stiffness: 3800, period: 4, amplitude: 0.01, noise: 0.3, latency: 0.035,
             period_variability: 0.2, amplitude_variability: 0.3}
  - name: stiffness step
    values: {stiffness: 3800, period: 4, amplitude: 0.01, noise: 0.3, latency: 0.035}
    stiffness_step: {at_cycles: 1.5, scale: 1.5}
  - name: hard breathing
    values: {stiffness: 5000, period: 3, amplitude: 0.01, noise: 0.3, latency: 0.035, inhale_fraction: 0.4,
             period_variability: 0.2, amplitude_variability: 0.3}
  - name: spring mount
    values: {stiffness: 3800, period: 4, amplitude: 0.01, noise: 0.3, latency: 0.035}
    spring_mount: true
traces: [asymmetric breathing, stiffness step, hard breathing]
