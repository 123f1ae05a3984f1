# paper: Zhang et al. (Sensors 2023) training scenario and its Fig. 9 generalisation set — stiffness 1500 / 3800 /
# 5000 N/m × breathing period 3 / 4 / 5 s, ±1 cm, 5 N — under harder conditions than the paper's own simulation:
# the UR5e's ≈ 35 ms command latency and a wrist sensor's 0.3 N noise (the `paper` randomisation preset).
description: "Zhang et al. 2023 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise"
base: paper
cycles: 3          # breaths per episode; the first one settles and is not scored
seeds: [1000, 1001, 1002]   # held out: tuning uses 0.., training its own (seed, world) streams
axes:
  stiffness: [1500, 3800, 5000]   # N/m
  period: [3, 4, 5]               # s
traces: ["stiffness=3800 period=4"]
