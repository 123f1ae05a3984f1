# servo: the paper scenario (3800 N/m, 4 s, ±1 cm, 0.3 N, 5 N) across the servo-model family a real UR5e may be —
# total command latency 20 / 35 / 50 / 60 ms × how servoj splits it: mostly smoothing (dead time 10 %), even (50 %),
# mostly dead time (90 %), and the second-order position loop (ζ = 0.6, dead time 10 %) — each run twice: with every
# controller told the cell's true latency (calibrated) and told the robot description's nominal 35 ms (uncalibrated,
# an arm nobody measured). The shipped policy trained on one member (5 ms + 30 ms first order): this grid is the
# baseline a training recipe over the family must beat (docs/evaluation.md, "The servo grid").
description: "paper scenario × servo member (latency 20–60 ms × dead-time share × form), calibrated and uncalibrated"
base: paper
cycles: 3
seeds: [4000, 4001, 4002]   # held out, apart from the paper, wide and sensitivity grids' seeds and training's
calibration: [calibrated, uncalibrated]
axes:
  latency: [0.02, 0.035, 0.05, 0.06]   # s, command-to-motion latency of the cell
  dead_time: [0.1, 0.5, 0.9]           # share of the latency that is pure dead time; the rest is smoothing
scenarios:
  - {name: latency=0.02 second_order, values: {latency: 0.02, dead_time: 0.1, second_order: 1, zeta: 0.6}}
  - {name: latency=0.035 second_order, values: {latency: 0.035, dead_time: 0.1, second_order: 1, zeta: 0.6}}
  - {name: latency=0.05 second_order, values: {latency: 0.05, dead_time: 0.1, second_order: 1, zeta: 0.6}}
  - {name: latency=0.06 second_order, values: {latency: 0.06, dead_time: 0.1, second_order: 1, zeta: 0.6}}
traces: ["latency=0.05 dead_time=0.9"]
