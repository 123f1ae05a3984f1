# Safety limits for the UR5e auscultation task (auscult.safety.limits.SafetyLimits; check with
# `auscult check-config`). Facts and sources: docs/reference.md §4 and §7, rules: docs/safety.md.
# The UR controller's own force limit has a 25 N tolerance and its planes 40 mm: far too coarse for a 5 N task,
# so these limits are the primary protection and the UR's safety functions only a backstop.
# z is the flange height relative to where the head touches the resting chest (end-exhale) at the site.

force:
  desired_n: 5.0             # the paper's 5 N target (docs/reference.md §1)
  success_band_n: 0.5        # ±0.5 N, the paper's success band
  soft_limit_n: 10.0         # 2× the target: stop descending well before the hard limit
  soft_limit_persist_s: 0.25 # ≥ 10 N held for a sixth of the shortest breath is no longer a transient: retract
  hard_limit_n: 15.0         # raw force; 9 × below ISO/TS 15066's 140 N chest limit, below the UR's 25 N tolerance
  hard_limit_debounce_samples: 2  # 2 ms of extra delay buys immunity to one-sample spikes (docs/safety.md §4)
  torque_limit_n_m: 2.0      # ~17 N sideways at the head 0.12 m below the flange; F/T range ±10 N·m

workspace:
  half_width_x_m: 0.01       # the head stays within 1 cm of the site horizontally
  half_width_y_m: 0.01       # likewise; the IK holds the head on its vertical line (drift limit below)
  z_min_m: -0.015            # 15 mm into the resting chest: ≤ 120 N at the stiffest 8 kN/m, below ISO's 140 N
  z_max_m: 0.08              # 40 mm above the highest chest (+40 mm at 2·α_max); a retract ends here at the latest

indentation:
  max_depth_m: 0.045         # 2·α_max (a deep breath from a contact at end-inhale) + 5 mm; 5 N indents 0.6–3.3 mm

tracking:
  max_speed_m_per_s: 0.1     # 0.2 mm per 2 ms cycle; above the chest's 0.084 m/s peak (patient below)
  max_accel_m_per_s2: 5.0    # the smoother limits the force loop was tuned with (EnvConfig.pipeline)
  max_jerk_m_per_s3: 1000.0  # likewise (EnvConfig.pipeline)
  max_step_m: 0.0002         # the env's action bound: |Δz| ≤ 0.2 mm per cycle

approach:
  speed_m_per_s: 0.01        # 10 mm/s: at 8 kN/m our own motion adds 80 N/s, 2.8 N over the 35 ms command delay
  max_accel_m_per_s2: 0.2    # 10 mm/s in 50 ms: a 0.2 kg head reads 0.04 N of inertia (at tracking's 5 m/s², 1 N)
  contact_detect_n: 1.0      # 3σ of the nominal 0.3 N raw noise (less once filtered); below the 4.5 N band bottom
  contact_persist_s: 0.02    # at wide's 1 N noise the filtered force crosses 1 N in air within 5 s, never for 20 ms
                             # (docs/safety.md §16); at 10 mm/s into 8 kN/m 20 ms adds 1.6 N

retract:
  max_speed_m_per_s: 0.15    # ≥ 1.5 × the chest's peak speed 2π·0.02/1.5 = 0.084 m/s (docs/safety.md §1)
  max_accel_m_per_s2: 8.0    # above tracking: reverses a 0.1 m/s descent in ~17 ms
  max_jerk_m_per_s3: 2000.0  # twice tracking: full retract acceleration within 4 ms
  distance_m: 0.05           # ≥ 2·α_max (40 mm) + 5 mm: clears the chest's whole excursion

watchdog:
  sensor_timeout_s: 0.008    # 4 cycles at 500 Hz (docs/safety.md §3: a few cycles, ≤ 10 ms)
  controller_timeout_s: 0.006  # 3 cycles: the controller runs in the same loop

contact:
  max_duration_s: 60.0       # one auscultation site is listened to for well under a minute
  lost_force_n: 0.5          # below half the contact-detect force the head is off the skin
  lost_duration_s: 0.5       # a third of the shortest breath

sensor_check:
  max_force_step_n: 6.0      # a bias jump; 4σ of a 1 N-noise sample-to-sample difference (wide preset's worst)
  geometry_settle_s: 1.0     # the hand-over's force rise is over (as the deploy summary's settling)
  geometry_window_s: 12.0    # two of the slowest 6 s breaths; blocks of 2 s
  geometry_tolerance_n: 8.0  # above the 6.1 N largest fault-free gap of 100 60 s `wide` episodes (docs/safety.md §8b)

joint_command:
  max_tracking_error_rad: 0.03   # 35 ms of lag at 0.2 rad/s is 0.007 rad; 0.03 rad is ~1.5 cm at the flange
  max_step_rad: 0.005            # below the UR5e's 180°/s joint limit (0.0063 rad per 2 ms cycle)
  min_manipulability: 0.01       # a fifth of the home pose's 0.053 m³ (computed from the DH table)
  max_xy_drift_m: 0.003          # 3 mm off the commanded vertical line
  max_orientation_drift_rad: 0.035  # 2° off the commanded (vertical) tool axis

drift:                       # the hold budget against a drifting F/T reading (docs/safety.md §16)
  sensor_rate_n_per_s: 0.1   # twice the wide preset's ±0.05 N/s (an assumption: UR states no drift; measure yours)
  force_budget_n: 3.0        # with the rate: a re-zero cycle every 30 s of hold; true force ≤ soft limit + 3 N
  clearance_m: 0.015         # 15 mm above 2·α_max: `wide`'s 3σ breaths reach 2·α_max + 5 mm (with the heartbeat)
  still_s: 0.2               # the arm at rest for 200 ms (the driver's zeroing averages the sensor's last samples)

calibration:                 # the calibration's excitation out of contact (docs/safety.md §17)
  max_speed_m_per_s: 0.01    # a servo of pure dead time shakes the tool into ≤ 3.6 N steps at it (19 N at 0.1 m/s)
  max_accel_m_per_s2: 2.0    # a 0.3 kg head's inertia reads 0.6 N, below approach.contact_detect_n's 1 N

patient:                     # the envelope these limits are checked against
  max_amplitude_m: 0.02      # deep breathing 10–20 mm; the wide preset's 15 mm plus its 30 % amplitude variability
  min_period_s: 1.5          # 40 breaths/min: the wide preset's 2 s minus its 20 % period variability, and more
  max_stiffness_n_per_m: 8000.0  # the wide preset's stiffest chest (docs/safety.md §1's 8 kN/m case)
  min_stiffness_n_per_m: 1500.0  # the wide preset's softest chest (the paper's test range starts there too)
