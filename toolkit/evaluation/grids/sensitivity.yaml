# sensitivity: the paper scenario (3800 N/m, 4 s, ±1 cm, 35 ms, 0.3 N) with ONE term of the `wide` preset at a time
# moved to the end of its wide range — which real-robot nuisance costs a controller its band. Breathing, stiffness and
# latency have their own axes in the `wide` grid; this grid is for the terms `wide` only draws at random (tool,
# placement, sensor read-out, servo), which a grid over the main axes cannot separate.
description: "paper scenario with one wide-preset nuisance at a time at the end of its range"
base: paper
cycles: 3
seeds: [3000, 3001, 3002]   # held out, apart from the paper and wide grids' seeds
scenarios:
  - {name: nominal, values: {}}
  - {name: tilt 10 deg, values: {surface_tilt_deg: 10}}
  - {name: tilt 20 deg, values: {surface_tilt_deg: 20}}
  - {name: tilt 10 deg + friction 1.0, values: {surface_tilt_deg: 10, surface_friction: 1.0}}
  - {name: offset 10 mm, values: {surface_offset_m: 0.01}}
  - {name: tangential 2 mm, values: {surface_tangential_amplitude_m: 0.002}}
  - {name: tool 0.15 kg, values: {tool_mass_kg: 0.15}}
  - {name: tool 0.30 kg, values: {tool_mass_kg: 0.3}}
  - {name: skin damping 5, values: {skin_damping_n_s_per_m: 5}}
  - {name: skin damping 50, values: {skin_damping_n_s_per_m: 50}}
  - {name: F/T noise 1.0 N, values: {ft_force_noise_n: 1.0}}
  - {name: torque noise 0.03, values: {ft_torque_noise_nm: 0.03}}
  - {name: F/T bias +0.5 N, values: {ft_bias_n: 0.5}}
  - {name: F/T drift +0.05 N/s, values: {ft_drift_n_per_s: 0.05}}
  - {name: F/T bandwidth 100 Hz, values: {ft_bandwidth_hz: 100}}
  - {name: obs latency 4 ms, values: {obs_latency_s: 0.004}}
  - {name: command jitter 4 ms, values: {command_latency_jitter_s: 0.004}}
  - {name: servo gain 0.8, values: {servo_gain_scale: 0.8}}
  - {name: servo gain 1.3, values: {servo_gain_scale: 1.3}}
  - {name: desired 3 N, values: {desired_force_n: 3}}
  - {name: desired 7 N, values: {desired_force_n: 7}}
traces: [nominal, tilt 20 deg]
