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
      command: auscult tune-baselines --out toolkit/evaluation/configs/baselines.yaml
      date: 2026-12-13 13:29 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 518.8
      designed:
        within_band_pct: 64.053
        rmse_n: 1.8275
        still_rmse_n: 0.1337
      chosen:
        within_band_pct: 64.053
        rmse_n: 1.8275
        still_rmse_n: 0.1337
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
          still_rmse_n: 0.1337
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
          still_rmse_n: 0.866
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
          still_rmse_n: 0.089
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
          still_rmse_n: 0.1023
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
          still_rmse_n: 0.1897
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
          still_rmse_n: 0.0738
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
          still_rmse_n: 0.4334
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
          still_rmse_n: 0.3386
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
          still_rmse_n: 0.3447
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
          still_rmse_n: 0.1273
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
          still_rmse_n: 0.1483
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
          still_rmse_n: 0.1526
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
          still_rmse_n: 0.1349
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
          still_rmse_n: 0.1873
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
          still_rmse_n: 0.1606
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
          still_rmse_n: 0.5831
  pi:
    params:
      force_pole_rad_per_s: 33.259
      kp_stiffness_ratio: 0.0830172
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out toolkit/evaluation/configs/baselines.yaml
      date: 2026-12-13 13:29 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 518.8
      designed:
        within_band_pct: 9.552
        rmse_n: 2.3766
        still_rmse_n: 0.1988
      chosen:
        within_band_pct: 18.894
        rmse_n: 1.611
        still_rmse_n: 0.3847
      candidates:
      - params:
          force_pole_rad_per_s: 18.0
          kp_stiffness_ratio: 0.03
        score:
          within_band_pct: 9.552
          rmse_n: 2.3766
          still_rmse_n: 0.1988
      - params:
          force_pole_rad_per_s: 25.2891
          kp_stiffness_ratio: 0.069515
        score:
          within_band_pct: 14.364
          rmse_n: 1.6691
          still_rmse_n: 0.3315
      - params:
          force_pole_rad_per_s: 11.544
          kp_stiffness_ratio: 0.00820846
        score:
          within_band_pct: 2.56
          rmse_n: 4.2896
          still_rmse_n: 0.0434
      - params:
          force_pole_rad_per_s: 10.3335
          kp_stiffness_ratio: 0.00360314
        score:
          within_band_pct: 2.316
          rmse_n: 4.4032
          still_rmse_n: 0.0382
      - params:
          force_pole_rad_per_s: 31.3069
          kp_stiffness_ratio: 0.0846484
        score:
          within_band_pct: 18.794
          rmse_n: 1.4259
          still_rmse_n: 0.3684
      - params:
          force_pole_rad_per_s: 55.1224
          kp_stiffness_ratio: 0.0331695
        score:
          within_band_pct: 11.861
          rmse_n: 3.6292
          still_rmse_n: 4.477
      - params:
          force_pole_rad_per_s: 5.15758
          kp_stiffness_ratio: 0.21567
        score:
          within_band_pct: 2.081
          rmse_n: 4.672
          still_rmse_n: 0.3995
      - params:
          force_pole_rad_per_s: 3.62587
          kp_stiffness_ratio: 0.0163003
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.0325
      - params:
          force_pole_rad_per_s: 40.4412
          kp_stiffness_ratio: 0.0662544
        score:
          within_band_pct: 17.79
          rmse_n: 2.368
          still_rmse_n: 0.4994
      - params:
          force_pole_rad_per_s: 53.0527
          kp_stiffness_ratio: 0.0935342
        score:
          within_band_pct: 11.631
          rmse_n: 3.6381
          still_rmse_n: null
      - params:
          force_pole_rad_per_s: 27.9216
          kp_stiffness_ratio: 0.3
        score:
          within_band_pct: 20.908
          rmse_n: 1.7319
          still_rmse_n: 0.6983
      - params:
          force_pole_rad_per_s: 28.407
          kp_stiffness_ratio: 0.045906
        score:
          within_band_pct: 16.174
          rmse_n: 1.5297
          still_rmse_n: 0.3266
      - params:
          force_pole_rad_per_s: 33.259
          kp_stiffness_ratio: 0.0830172
        score:
          within_band_pct: 18.894
          rmse_n: 1.611
          still_rmse_n: 0.3847
      - params:
          force_pole_rad_per_s: 43.0895
          kp_stiffness_ratio: 0.0533412
        score:
          within_band_pct: 17.258
          rmse_n: 2.4224
          still_rmse_n: 0.5089
      - params:
          force_pole_rad_per_s: 39.8415
          kp_stiffness_ratio: 0.129773
        score:
          within_band_pct: 17.461
          rmse_n: 2.4537
          still_rmse_n: 0.929
      - params:
          force_pole_rad_per_s: 25.6314
          kp_stiffness_ratio: 0.0918633
        score:
          within_band_pct: 14.825
          rmse_n: 1.6209
          still_rmse_n: 0.3765
  avic:
    params:
      mass_kg: 0.540158
      damping_n_s_per_m: 136.547
      update_rate: 0.00492564
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out toolkit/evaluation/configs/baselines.yaml
      date: 2026-12-13 13:29 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 518.8
      designed:
        within_band_pct: 19.081
        rmse_n: 1.3956
        still_rmse_n: 0.0598
      chosen:
        within_band_pct: 28.539
        rmse_n: 0.9481
        still_rmse_n: 0.0842
      candidates:
      - params:
          mass_kg: 1.0
          damping_n_s_per_m: 200.0
          update_rate: 0.005
        score:
          within_band_pct: 19.081
          rmse_n: 1.3956
          still_rmse_n: 0.0598
      - params:
          mass_kg: 0.648343
          damping_n_s_per_m: 41.5189
          update_rate: 0.0195172
        score:
          within_band_pct: 33.146
          rmse_n: 3.3951
          still_rmse_n: null
      - params:
          mass_kg: 6.8743
          damping_n_s_per_m: 1122.23
          update_rate: 0.000174163
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.0819
      - params:
          mass_kg: 0.118566
          damping_n_s_per_m: 80.0621
          update_rate: 0.000644456
        score:
          within_band_pct: 16.37
          rmse_n: 2.5722
          still_rmse_n: 1.5397
      - params:
          mass_kg: 3.11247
          damping_n_s_per_m: 400.987
          update_rate: 0.00688424
        score:
          within_band_pct: 11.103
          rmse_n: 2.435
          still_rmse_n: 0.048
      - params:
          mass_kg: 2.04325
          damping_n_s_per_m: 1558.85
          update_rate: 0.00160015
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.6553
      - params:
          mass_kg: 1.04059
          damping_n_s_per_m: 143.709
          update_rate: 0.0560253
        score:
          within_band_pct: 20.179
          rmse_n: 3.5202
          still_rmse_n: null
      - params:
          mass_kg: 0.330722
          damping_n_s_per_m: 303.563
          update_rate: 0.00497448
        score:
          within_band_pct: 11.61
          rmse_n: 2.2001
          still_rmse_n: 0.0701
      - params:
          mass_kg: 0.682102
          damping_n_s_per_m: 500.698
          update_rate: 0.00307417
        score:
          within_band_pct: 1.702
          rmse_n: 4.5652
          still_rmse_n: 0.1199
      - params:
          mass_kg: 0.81168
          damping_n_s_per_m: 131.81
          update_rate: 0.00393671
        score:
          within_band_pct: 25.366
          rmse_n: 1.0491
          still_rmse_n: 0.0872
      - params:
          mass_kg: 0.997298
          damping_n_s_per_m: 270.069
          update_rate: 0.00327962
        score:
          within_band_pct: 10.116
          rmse_n: 2.5877
          still_rmse_n: 0.0608
      - params:
          mass_kg: 0.918005
          damping_n_s_per_m: 114.914
          update_rate: 0.00282325
        score:
          within_band_pct: 24.405
          rmse_n: 1.0734
          still_rmse_n: 0.1038
      - params:
          mass_kg: 3.55764
          damping_n_s_per_m: 300.562
          update_rate: 0.00291436
        score:
          within_band_pct: 7.226
          rmse_n: 3.1963
          still_rmse_n: 0.0703
      - params:
          mass_kg: 0.540158
          damping_n_s_per_m: 136.547
          update_rate: 0.00492564
        score:
          within_band_pct: 28.539
          rmse_n: 0.9481
          still_rmse_n: 0.0842
      - params:
          mass_kg: 1.01612
          damping_n_s_per_m: 149.474
          update_rate: 0.00205588
        score:
          within_band_pct: 16.615
          rmse_n: 1.5415
          still_rmse_n: 0.0811
      - params:
          mass_kg: 1.9252
          damping_n_s_per_m: 238.655
          update_rate: 0.00386011
        score:
          within_band_pct: 12.879
          rmse_n: 1.9802
          still_rmse_n: 0.0556
  explicit_force:
    params:
      kp_m_per_n: 1.83148e-05
      kd_m_s_per_n: 1.24761e-09
      rate_compensation_m: 5.32245e-07
      error_compensation_m: 2.72698e-06
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out toolkit/evaluation/configs/baselines.yaml
      date: 2026-12-13 13:29 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 518.8
      designed:
        within_band_pct: 9.82
        rmse_n: 2.421
        still_rmse_n: 0.1562
      chosen:
        within_band_pct: 16.933
        rmse_n: 1.8378
        still_rmse_n: 0.4075
      candidates:
      - params:
          kp_m_per_n: 9.5e-06
          kd_m_s_per_n: 1.6e-08
          rate_compensation_m: 2.0e-07
          error_compensation_m: 2.0e-07
        score:
          within_band_pct: 9.82
          rmse_n: 2.421
          still_rmse_n: 0.1562
      - params:
          kp_m_per_n: 6.85422e-06
          kd_m_s_per_n: 6.78656e-08
          rate_compensation_m: 3.01137e-07
          error_compensation_m: 2.54734e-06
        score:
          within_band_pct: 8.583
          rmse_n: 3.0081
          still_rmse_n: 0.321
      - params:
          kp_m_per_n: 1.49057e-05
          kd_m_s_per_n: 1.68952e-08
          rate_compensation_m: 4.54056e-07
          error_compensation_m: 2.73462e-06
        score:
          within_band_pct: 16.788
          rmse_n: 1.4774
          still_rmse_n: 0.3645
      - params:
          kp_m_per_n: 3.59826e-06
          kd_m_s_per_n: 3.12767e-08
          rate_compensation_m: 2.98991e-06
          error_compensation_m: 1.61815e-06
        score:
          within_band_pct: 1.576
          rmse_n: 4.7462
          still_rmse_n: 0.2676
      - params:
          kp_m_per_n: 9.68612e-06
          kd_m_s_per_n: 3.50119e-09
          rate_compensation_m: 2.08419e-06
          error_compensation_m: 2.09199e-06
        score:
          within_band_pct: 11.282
          rmse_n: 2.2109
          still_rmse_n: 0.2859
      - params:
          kp_m_per_n: 2.21691e-06
          kd_m_s_per_n: 1.40461e-09
          rate_compensation_m: 1.71211e-06
          error_compensation_m: 5.63976e-07
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.0342
      - params:
          kp_m_per_n: 1.10107e-06
          kd_m_s_per_n: 8.8841e-07
          rate_compensation_m: 1.20529e-06
          error_compensation_m: 1.14338e-06
        score:
          within_band_pct: 1.47
          rmse_n: 4.7377
          still_rmse_n: 3.5701
      - params:
          kp_m_per_n: 3.91329e-05
          kd_m_s_per_n: 3.46411e-07
          rate_compensation_m: 2.46354e-06
          error_compensation_m: 3.68872e-07
        score:
          within_band_pct: 5.021
          rmse_n: 3.9217
          still_rmse_n: null
      - params:
          kp_m_per_n: 1.37405e-05
          kd_m_s_per_n: 1.17193e-08
          rate_compensation_m: 0.0
          error_compensation_m: 2.76931e-06
        score:
          within_band_pct: 15.431
          rmse_n: 1.5725
          still_rmse_n: 0.3223
      - params:
          kp_m_per_n: 1.00426e-05
          kd_m_s_per_n: 8.45195e-09
          rate_compensation_m: 2.61977e-07
          error_compensation_m: 2.95431e-06
        score:
          within_band_pct: 12.351
          rmse_n: 2.0641
          still_rmse_n: 0.2803
      - params:
          kp_m_per_n: 9.67891e-06
          kd_m_s_per_n: 6.27303e-09
          rate_compensation_m: 6.46012e-07
          error_compensation_m: 2.96093e-06
        score:
          within_band_pct: 12.336
          rmse_n: 2.136
          still_rmse_n: 0.2574
      - params:
          kp_m_per_n: 1.04647e-05
          kd_m_s_per_n: 2.49162e-08
          rate_compensation_m: 3.66566e-07
          error_compensation_m: 2.825e-06
        score:
          within_band_pct: 12.104
          rmse_n: 2.0113
          still_rmse_n: 0.2993
      - params:
          kp_m_per_n: 9.36137e-06
          kd_m_s_per_n: 3.00352e-08
          rate_compensation_m: 8.15034e-07
          error_compensation_m: 2.92574e-06
        score:
          within_band_pct: 11.203
          rmse_n: 2.2265
          still_rmse_n: 0.3062
      - params:
          kp_m_per_n: 1.83148e-05
          kd_m_s_per_n: 1.24761e-09
          rate_compensation_m: 5.32245e-07
          error_compensation_m: 2.72698e-06
        score:
          within_band_pct: 16.933
          rmse_n: 1.8378
          still_rmse_n: 0.4075
      - params:
          kp_m_per_n: 1.41187e-05
          kd_m_s_per_n: 1.09292e-08
          rate_compensation_m: 4.70666e-07
          error_compensation_m: 2.85825e-06
        score:
          within_band_pct: 15.991
          rmse_n: 1.5313
          still_rmse_n: 0.3475
      - params:
          kp_m_per_n: 1.35236e-05
          kd_m_s_per_n: 1.22677e-08
          rate_compensation_m: 8.22982e-07
          error_compensation_m: 2.40301e-06
        score:
          within_band_pct: 14.872
          rmse_n: 1.6129
          still_rmse_n: 0.3362
