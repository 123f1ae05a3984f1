# Written by `auscult tune-baselines` (auscult.evaluation.tuning). Each baseline: the chosen params and
# the tuning record (method, budget, objective, scenarios, seeds, designed vs chosen score, every
# evaluated candidate). Edit by hand only with a note of why; rerun the command to retune.
description: Classical baselines' parameters for auscult eval, tuned by `auscult tune-baselines` with equal budgets
  (auscult.evaluation.tuning); every field's unit and designed value are documented in auscult.controllers.
baselines:
  pi_feedforward:
    params:
      fit_window_s: 0.25
      fit_degree: 2
      lowpass_s: 0.02
      stiffness_scale: 1.0
      horizon_extra_s: 0.008
      feedforward_gain: 1.0
      force_pole_rad_per_s: 5.0
      kp_stiffness_ratio: 0.01
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out /tmp/exp/baselines_weld.yaml
      date: 2026-12-13 13:17 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 508.6
      designed:
        within_band_pct: 64.053
        rmse_n: 1.8275
      chosen:
        within_band_pct: 64.053
        rmse_n: 1.8275
      candidates:
      - params:
          fit_window_s: 0.25
          fit_degree: 2.0
          lowpass_s: 0.02
          stiffness_scale: 1.0
          horizon_extra_s: 0.008
          feedforward_gain: 1.0
          force_pole_rad_per_s: 5.0
          kp_stiffness_ratio: 0.01
        score:
          within_band_pct: 64.053
          rmse_n: 1.8275
      - params:
          fit_window_s: 0.235319
          fit_degree: 2.0
          lowpass_s: 0.0155514
          stiffness_scale: 0.952535
          horizon_extra_s: 0.00990104
          feedforward_gain: 0.912667
          force_pole_rad_per_s: 28.1222
          kp_stiffness_ratio: 0.00356931
        score:
          within_band_pct: 12.35
          rmse_n: 3.4615
      - params:
          fit_window_s: 0.305636
          fit_degree: 1.0
          lowpass_s: 0.00755354
          stiffness_scale: 0.55943
          horizon_extra_s: 0.0143053
          feedforward_gain: 0.787614
          force_pole_rad_per_s: 8.73384
          kp_stiffness_ratio: 0.00116119
        score:
          within_band_pct: 28.293
          rmse_n: 0.8399
      - params:
          fit_window_s: 0.2794
          fit_degree: 2.0
          lowpass_s: 0.0219008
          stiffness_scale: 1.17871
          horizon_extra_s: 0.0181687
          feedforward_gain: 0.728741
          force_pole_rad_per_s: 0.928687
          kp_stiffness_ratio: 0.0173337
        score:
          within_band_pct: 0.061
          rmse_n: 5.0042
      - params:
          fit_window_s: 0.369653
          fit_degree: 2.0
          lowpass_s: 0.0388361
          stiffness_scale: 0.723064
          horizon_extra_s: 0.0259372
          feedforward_gain: 0.56052
          force_pole_rad_per_s: 1.80901
          kp_stiffness_ratio: 0.00395693
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
      - params:
          fit_window_s: 0.349298
          fit_degree: 1.0
          lowpass_s: 0.00383997
          stiffness_scale: 1.01995
          horizon_extra_s: 0.0254662
          feedforward_gain: 1.01316
          force_pole_rad_per_s: 3.07491
          kp_stiffness_ratio: 0.0108865
        score:
          within_band_pct: 24.81
          rmse_n: 1.4408
      - params:
          fit_window_s: 0.183113
          fit_degree: 1.0
          lowpass_s: 0.0283119
          stiffness_scale: 0.64999
          horizon_extra_s: 0.00182241
          feedforward_gain: 1.1566
          force_pole_rad_per_s: 16.6669
          kp_stiffness_ratio: 0.0500839
        score:
          within_band_pct: 36.819
          rmse_n: 2.073
      - params:
          fit_window_s: 0.202144
          fit_degree: 2.0
          lowpass_s: 0.0314138
          stiffness_scale: 0.852931
          horizon_extra_s: 0.00765337
          feedforward_gain: 0.447389
          force_pole_rad_per_s: 0.768325
          kp_stiffness_ratio: 0.0826931
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
      - params:
          fit_window_s: 0.201626
          fit_degree: 2.0
          lowpass_s: 0.0191819
          stiffness_scale: 0.927
          horizon_extra_s: 0.00983937
          feedforward_gain: 0.983974
          force_pole_rad_per_s: 4.18108
          kp_stiffness_ratio: 0.0127048
        score:
          within_band_pct: 43.314
          rmse_n: 2.0745
      - params:
          fit_window_s: 0.238086
          fit_degree: 2.0
          lowpass_s: 0.0214058
          stiffness_scale: 0.966797
          horizon_extra_s: 0.00216721
          feedforward_gain: 0.89538
          force_pole_rad_per_s: 7.80234
          kp_stiffness_ratio: 0.00976965
        score:
          within_band_pct: 31.378
          rmse_n: 2.0757
      - params:
          fit_window_s: 0.242922
          fit_degree: 2.0
          lowpass_s: 0.0148694
          stiffness_scale: 0.959004
          horizon_extra_s: 0.00658224
          feedforward_gain: 1.04691
          force_pole_rad_per_s: 3.81051
          kp_stiffness_ratio: 0.00753905
        score:
          within_band_pct: 35.485
          rmse_n: 2.0458
      - params:
          fit_window_s: 0.209871
          fit_degree: 2.0
          lowpass_s: 0.0232246
          stiffness_scale: 0.966654
          horizon_extra_s: 0.00849002
          feedforward_gain: 0.896588
          force_pole_rad_per_s: 4.12168
          kp_stiffness_ratio: 0.0188621
        score:
          within_band_pct: 15.299
          rmse_n: 2.3702
      - params:
          fit_window_s: 0.253393
          fit_degree: 2.0
          lowpass_s: 0.0168512
          stiffness_scale: 1.04062
          horizon_extra_s: 0.00741348
          feedforward_gain: 1.04527
          force_pole_rad_per_s: 4.98526
          kp_stiffness_ratio: 0.00772254
        score:
          within_band_pct: 45.01
          rmse_n: 1.9676
      - params:
          fit_window_s: 0.22831
          fit_degree: 2.0
          lowpass_s: 0.0196906
          stiffness_scale: 0.858834
          horizon_extra_s: 0.0060542
          feedforward_gain: 1.05424
          force_pole_rad_per_s: 4.07437
          kp_stiffness_ratio: 0.0187107
        score:
          within_band_pct: 19.475
          rmse_n: 3.1574
      - params:
          fit_window_s: 0.27506
          fit_degree: 2.0
          lowpass_s: 0.0181111
          stiffness_scale: 0.929664
          horizon_extra_s: 0.0059001
          feedforward_gain: 0.882149
          force_pole_rad_per_s: 8.1871
          kp_stiffness_ratio: 0.0208037
        score:
          within_band_pct: 29.837
          rmse_n: 2.0994
      - params:
          fit_window_s: 0.218597
          fit_degree: 2.0
          lowpass_s: 0.012926
          stiffness_scale: 0.93253
          horizon_extra_s: 0.0
          feedforward_gain: 0.908618
          force_pole_rad_per_s: 8.50318
          kp_stiffness_ratio: 0.00852836
        score:
          within_band_pct: 30.449
          rmse_n: 2.1756
  pi:
    params:
      force_pole_rad_per_s: 27.9216
      kp_stiffness_ratio: 0.3
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out /tmp/exp/baselines_weld.yaml
      date: 2026-12-13 13:17 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 508.6
      designed:
        within_band_pct: 9.552
        rmse_n: 2.3766
      chosen:
        within_band_pct: 20.908
        rmse_n: 1.7319
      candidates:
      - params:
          force_pole_rad_per_s: 18.0
          kp_stiffness_ratio: 0.03
        score:
          within_band_pct: 9.552
          rmse_n: 2.3766
      - params:
          force_pole_rad_per_s: 25.2891
          kp_stiffness_ratio: 0.069515
        score:
          within_band_pct: 14.364
          rmse_n: 1.6691
      - params:
          force_pole_rad_per_s: 11.544
          kp_stiffness_ratio: 0.00820846
        score:
          within_band_pct: 2.56
          rmse_n: 4.2896
      - params:
          force_pole_rad_per_s: 10.3335
          kp_stiffness_ratio: 0.00360314
        score:
          within_band_pct: 2.316
          rmse_n: 4.4032
      - params:
          force_pole_rad_per_s: 31.3069
          kp_stiffness_ratio: 0.0846484
        score:
          within_band_pct: 18.794
          rmse_n: 1.4259
      - params:
          force_pole_rad_per_s: 55.1224
          kp_stiffness_ratio: 0.0331695
        score:
          within_band_pct: 11.861
          rmse_n: 3.6292
      - params:
          force_pole_rad_per_s: 5.15758
          kp_stiffness_ratio: 0.21567
        score:
          within_band_pct: 2.081
          rmse_n: 4.672
      - params:
          force_pole_rad_per_s: 3.62587
          kp_stiffness_ratio: 0.0163003
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
      - params:
          force_pole_rad_per_s: 40.4412
          kp_stiffness_ratio: 0.0662544
        score:
          within_band_pct: 17.79
          rmse_n: 2.368
      - params:
          force_pole_rad_per_s: 53.0527
          kp_stiffness_ratio: 0.0935342
        score:
          within_band_pct: 11.631
          rmse_n: 3.6381
      - params:
          force_pole_rad_per_s: 27.9216
          kp_stiffness_ratio: 0.3
        score:
          within_band_pct: 20.908
          rmse_n: 1.7319
      - params:
          force_pole_rad_per_s: 28.407
          kp_stiffness_ratio: 0.045906
        score:
          within_band_pct: 16.174
          rmse_n: 1.5297
      - params:
          force_pole_rad_per_s: 33.259
          kp_stiffness_ratio: 0.0830172
        score:
          within_band_pct: 18.894
          rmse_n: 1.611
      - params:
          force_pole_rad_per_s: 43.0895
          kp_stiffness_ratio: 0.0533412
        score:
          within_band_pct: 17.258
          rmse_n: 2.4224
      - params:
          force_pole_rad_per_s: 39.8415
          kp_stiffness_ratio: 0.129773
        score:
          within_band_pct: 17.461
          rmse_n: 2.4537
      - params:
          force_pole_rad_per_s: 25.6314
          kp_stiffness_ratio: 0.0918633
        score:
          within_band_pct: 14.825
          rmse_n: 1.6209
  avic:
    params:
      mass_kg: 0.442236
      damping_n_s_per_m: 103.942
      update_rate: 0.0119999
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out /tmp/exp/baselines_weld.yaml
      date: 2026-12-13 13:17 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 508.6
      designed:
        within_band_pct: 19.081
        rmse_n: 1.3956
      chosen:
        within_band_pct: 52.619
        rmse_n: 1.6464
      candidates:
      - params:
          mass_kg: 1.0
          damping_n_s_per_m: 200.0
          update_rate: 0.005
        score:
          within_band_pct: 19.081
          rmse_n: 1.3956
      - params:
          mass_kg: 0.648343
          damping_n_s_per_m: 41.5189
          update_rate: 0.0195172
        score:
          within_band_pct: 33.146
          rmse_n: 3.3951
      - params:
          mass_kg: 6.8743
          damping_n_s_per_m: 1122.23
          update_rate: 0.000174163
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
      - params:
          mass_kg: 0.118566
          damping_n_s_per_m: 80.0621
          update_rate: 0.000644456
        score:
          within_band_pct: 16.37
          rmse_n: 2.5722
      - params:
          mass_kg: 3.11247
          damping_n_s_per_m: 400.987
          update_rate: 0.00688424
        score:
          within_band_pct: 11.103
          rmse_n: 2.435
      - params:
          mass_kg: 2.04325
          damping_n_s_per_m: 1558.85
          update_rate: 0.00160015
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
      - params:
          mass_kg: 1.04059
          damping_n_s_per_m: 143.709
          update_rate: 0.0560253
        score:
          within_band_pct: 20.179
          rmse_n: 3.5202
      - params:
          mass_kg: 0.330722
          damping_n_s_per_m: 303.563
          update_rate: 0.00497448
        score:
          within_band_pct: 11.61
          rmse_n: 2.2001
      - params:
          mass_kg: 0.442236
          damping_n_s_per_m: 103.942
          update_rate: 0.0119999
        score:
          within_band_pct: 52.619
          rmse_n: 1.6464
      - params:
          mass_kg: 0.526248
          damping_n_s_per_m: 40.0
          update_rate: 0.0153668
        score:
          within_band_pct: 33.306
          rmse_n: 3.3925
      - params:
          mass_kg: 0.646591
          damping_n_s_per_m: 56.0649
          update_rate: 0.0128018
        score:
          within_band_pct: 33.059
          rmse_n: 3.3995
      - params:
          mass_kg: 0.595182
          damping_n_s_per_m: 40.0
          update_rate: 0.0110204
        score:
          within_band_pct: 33.148
          rmse_n: 3.3986
      - params:
          mass_kg: 2.30657
          damping_n_s_per_m: 62.3951
          update_rate: 0.011376
        score:
          within_band_pct: 32.215
          rmse_n: 3.4128
      - params:
          mass_kg: 0.350208
          damping_n_s_per_m: 40.0
          update_rate: 0.019227
        score:
          within_band_pct: 23.703
          rmse_n: 3.4841
      - params:
          mass_kg: 0.658795
          damping_n_s_per_m: 40.0
          update_rate: 0.00802502
        score:
          within_band_pct: 32.72
          rmse_n: 3.4094
      - params:
          mass_kg: 1.24819
          damping_n_s_per_m: 49.5435
          update_rate: 0.0150677
        score:
          within_band_pct: 33.163
          rmse_n: 3.3928
  explicit_force:
    params:
      kp_m_per_n: 1.83148e-05
      kd_m_s_per_n: 1.24761e-09
      rate_compensation_m: 5.32245e-07
      error_compensation_m: 2.72698e-06
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out /tmp/exp/baselines_weld.yaml
      date: 2026-12-13 13:17 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 508.6
      designed:
        within_band_pct: 9.82
        rmse_n: 2.421
      chosen:
        within_band_pct: 16.933
        rmse_n: 1.8378
      candidates:
      - params:
          kp_m_per_n: 9.5e-06
          kd_m_s_per_n: 1.6e-08
          rate_compensation_m: 2.0e-07
          error_compensation_m: 2.0e-07
        score:
          within_band_pct: 9.82
          rmse_n: 2.421
      - params:
          kp_m_per_n: 6.85422e-06
          kd_m_s_per_n: 6.78656e-08
          rate_compensation_m: 3.01137e-07
          error_compensation_m: 2.54734e-06
        score:
          within_band_pct: 8.583
          rmse_n: 3.0081
      - params:
          kp_m_per_n: 1.49057e-05
          kd_m_s_per_n: 1.68952e-08
          rate_compensation_m: 4.54056e-07
          error_compensation_m: 2.73462e-06
        score:
          within_band_pct: 16.788
          rmse_n: 1.4774
      - params:
          kp_m_per_n: 3.59826e-06
          kd_m_s_per_n: 3.12767e-08
          rate_compensation_m: 2.98991e-06
          error_compensation_m: 1.61815e-06
        score:
          within_band_pct: 1.576
          rmse_n: 4.7462
      - params:
          kp_m_per_n: 9.68612e-06
          kd_m_s_per_n: 3.50119e-09
          rate_compensation_m: 2.08419e-06
          error_compensation_m: 2.09199e-06
        score:
          within_band_pct: 11.282
          rmse_n: 2.2109
      - params:
          kp_m_per_n: 2.21691e-06
          kd_m_s_per_n: 1.40461e-09
          rate_compensation_m: 1.71211e-06
          error_compensation_m: 5.63976e-07
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
      - params:
          kp_m_per_n: 1.10107e-06
          kd_m_s_per_n: 8.8841e-07
          rate_compensation_m: 1.20529e-06
          error_compensation_m: 1.14338e-06
        score:
          within_band_pct: 1.47
          rmse_n: 4.7377
      - params:
          kp_m_per_n: 3.91329e-05
          kd_m_s_per_n: 3.46411e-07
          rate_compensation_m: 2.46354e-06
          error_compensation_m: 3.68872e-07
        score:
          within_band_pct: 5.021
          rmse_n: 3.9217
      - params:
          kp_m_per_n: 1.37405e-05
          kd_m_s_per_n: 1.17193e-08
          rate_compensation_m: 0.0
          error_compensation_m: 2.76931e-06
        score:
          within_band_pct: 15.431
          rmse_n: 1.5725
      - params:
          kp_m_per_n: 1.00426e-05
          kd_m_s_per_n: 8.45195e-09
          rate_compensation_m: 2.61977e-07
          error_compensation_m: 2.95431e-06
        score:
          within_band_pct: 12.351
          rmse_n: 2.0641
      - params:
          kp_m_per_n: 9.67891e-06
          kd_m_s_per_n: 6.27303e-09
          rate_compensation_m: 6.46012e-07
          error_compensation_m: 2.96093e-06
        score:
          within_band_pct: 12.336
          rmse_n: 2.136
      - params:
          kp_m_per_n: 1.04647e-05
          kd_m_s_per_n: 2.49162e-08
          rate_compensation_m: 3.66566e-07
          error_compensation_m: 2.825e-06
        score:
          within_band_pct: 12.104
          rmse_n: 2.0113
      - params:
          kp_m_per_n: 9.36137e-06
          kd_m_s_per_n: 3.00352e-08
          rate_compensation_m: 8.15034e-07
          error_compensation_m: 2.92574e-06
        score:
          within_band_pct: 11.203
          rmse_n: 2.2265
      - params:
          kp_m_per_n: 1.83148e-05
          kd_m_s_per_n: 1.24761e-09
          rate_compensation_m: 5.32245e-07
          error_compensation_m: 2.72698e-06
        score:
          within_band_pct: 16.933
          rmse_n: 1.8378
      - params:
          kp_m_per_n: 1.41187e-05
          kd_m_s_per_n: 1.09292e-08
          rate_compensation_m: 4.70666e-07
          error_compensation_m: 2.85825e-06
        score:
          within_band_pct: 15.991
          rmse_n: 1.5313
      - params:
          kp_m_per_n: 1.35236e-05
          kd_m_s_per_n: 1.22677e-08
          rate_compensation_m: 8.22982e-07
          error_compensation_m: 2.40301e-06
        score:
          within_band_pct: 14.872
          rmse_n: 1.6129
