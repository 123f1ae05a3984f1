# Written by `auscult tune-baselines` (auscult.evaluation.tuning). Each baseline: the chosen params and
# the tuning record (method, budget, objective, scenarios, seeds, designed vs chosen score, every
# evaluated candidate). Edit by hand only with a note of why; rerun the command to retune.
description: Classical baselines' parameters for auscult eval, tuned by `auscult tune-baselines` with equal budgets
  (auscult.evaluation.tuning); every field's unit and designed value are documented in auscult.controllers.
baselines:
  pi_feedforward:
    params:
      fit_window_s: 0.309029
      fit_degree: 1
      lowpass_s: 0.00440477
      stiffness_scale: 0.60005
      horizon_extra_s: 0.0137188
      feedforward_gain: 0.832879
      force_pole_rad_per_s: 8.70809
      kp_stiffness_ratio: 0.001
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --randomize wide --out toolkit/evaluation/configs/baselines_wide.yaml
      date: 2026-12-14 06:37 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 24 random draws of `wide` (each episode its own draw of every randomised term; its period and command
        latency pinned, so its breaths are its own and the baselines are told its latency), rigid tool; 2 breaths
        per episode, the first not scored
      seeds:
      - 0
      cycles: 2
      wall_s: 381.1
      designed:
        within_band_pct: 16.102
        rmse_n: 3.1847
        still_rmse_n: 0.1016
      chosen:
        within_band_pct: 24.34
        rmse_n: 1.75
        still_rmse_n: 0.0604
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
          within_band_pct: 16.102
          rmse_n: 3.1847
          still_rmse_n: 0.1016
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
          within_band_pct: 20.026
          rmse_n: 3.5832
          still_rmse_n: 0.1289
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
          within_band_pct: 20.406
          rmse_n: 1.9857
          still_rmse_n: 0.0604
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
          within_band_pct: 0.917
          rmse_n: 4.8436
          still_rmse_n: 0.0895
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
          within_band_pct: 2.65
          rmse_n: 4.5778
          still_rmse_n: 0.1848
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
          within_band_pct: 13.412
          rmse_n: 2.7078
          still_rmse_n: 0.0638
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
          within_band_pct: 18.004
          rmse_n: 2.6853
          still_rmse_n: 0.1112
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
          within_band_pct: 1.646
          rmse_n: 4.3502
          still_rmse_n: 0.2467
      - params:
          fit_window_s: 0.257262
          fit_degree: 1.0
          lowpass_s: 0.00673545
          stiffness_scale: 0.5
          horizon_extra_s: 0.0161447
          feedforward_gain: 0.771587
          force_pole_rad_per_s: 7.30337
          kp_stiffness_ratio: 0.00147527
        score:
          within_band_pct: 19.714
          rmse_n: 2.1417
          still_rmse_n: 0.0735
      - params:
          fit_window_s: 0.293721
          fit_degree: 1.0
          lowpass_s: 0.00895936
          stiffness_scale: 0.526227
          horizon_extra_s: 0.00847254
          feedforward_gain: 0.682993
          force_pole_rad_per_s: 13.6289
          kp_stiffness_ratio: 0.00113444
        score:
          within_band_pct: 21.232
          rmse_n: 2.057
          still_rmse_n: 0.0588
      - params:
          fit_window_s: 0.298557
          fit_degree: 1.0
          lowpass_s: 0.00242294
          stiffness_scale: 0.518434
          horizon_extra_s: 0.0128876
          feedforward_gain: 0.834521
          force_pole_rad_per_s: 6.65608
          kp_stiffness_ratio: 0.001
        score:
          within_band_pct: 21.687
          rmse_n: 1.8993
          still_rmse_n: 0.0542
      - params:
          fit_window_s: 0.265507
          fit_degree: 1.0
          lowpass_s: 0.0107781
          stiffness_scale: 0.526084
          horizon_extra_s: 0.0147954
          feedforward_gain: 0.684202
          force_pole_rad_per_s: 7.19962
          kp_stiffness_ratio: 0.00219024
        score:
          within_band_pct: 15.93
          rmse_n: 2.4336
          still_rmse_n: 0.0568
      - params:
          fit_window_s: 0.309029
          fit_degree: 1.0
          lowpass_s: 0.00440477
          stiffness_scale: 0.60005
          horizon_extra_s: 0.0137188
          feedforward_gain: 0.832879
          force_pole_rad_per_s: 8.70809
          kp_stiffness_ratio: 0.001
        score:
          within_band_pct: 24.34
          rmse_n: 1.75
          still_rmse_n: 0.0604
      - params:
          fit_window_s: 0.283945
          fit_degree: 1.0
          lowpass_s: 0.00724416
          stiffness_scale: 0.5
          horizon_extra_s: 0.0123595
          feedforward_gain: 0.841857
          force_pole_rad_per_s: 7.11699
          kp_stiffness_ratio: 0.00217266
        score:
          within_band_pct: 21.743
          rmse_n: 2.0433
          still_rmse_n: 0.0609
      - params:
          fit_window_s: 0.330695
          fit_degree: 1.0
          lowpass_s: 0.00566468
          stiffness_scale: 0.5
          horizon_extra_s: 0.0122054
          feedforward_gain: 0.669762
          force_pole_rad_per_s: 14.301
          kp_stiffness_ratio: 0.0024157
        score:
          within_band_pct: 21.913
          rmse_n: 2.1395
          still_rmse_n: 0.0697
      - params:
          fit_window_s: 0.274232
          fit_degree: 1.0
          lowpass_s: 0.000479492
          stiffness_scale: 0.5
          horizon_extra_s: 0.00498632
          feedforward_gain: 0.696231
          force_pole_rad_per_s: 14.8531
          kp_stiffness_ratio: 0.001
        score:
          within_band_pct: 23.634
          rmse_n: 2.0811
          still_rmse_n: 0.0755
  pi:
    params:
      force_pole_rad_per_s: 40.4412
      kp_stiffness_ratio: 0.0662544
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --randomize wide --out toolkit/evaluation/configs/baselines_wide.yaml
      date: 2026-12-14 06:37 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 24 random draws of `wide` (each episode its own draw of every randomised term; its period and command
        latency pinned, so its breaths are its own and the baselines are told its latency), rigid tool; 2 breaths
        per episode, the first not scored
      seeds:
      - 0
      cycles: 2
      wall_s: 381.1
      designed:
        within_band_pct: 16.554
        rmse_n: 2.6832
        still_rmse_n: 0.0439
      chosen:
        within_band_pct: 32.194
        rmse_n: 1.4333
        still_rmse_n: 0.0753
      candidates:
      - params:
          force_pole_rad_per_s: 18.0
          kp_stiffness_ratio: 0.03
        score:
          within_band_pct: 16.554
          rmse_n: 2.6832
          still_rmse_n: 0.0439
      - params:
          force_pole_rad_per_s: 25.2891
          kp_stiffness_ratio: 0.069515
        score:
          within_band_pct: 25.236
          rmse_n: 1.7623
          still_rmse_n: 0.0615
      - params:
          force_pole_rad_per_s: 11.544
          kp_stiffness_ratio: 0.00820846
        score:
          within_band_pct: 8.862
          rmse_n: 3.6761
          still_rmse_n: 0.034
      - params:
          force_pole_rad_per_s: 10.3335
          kp_stiffness_ratio: 0.00360314
        score:
          within_band_pct: 7.922
          rmse_n: 3.9129
          still_rmse_n: 0.0319
      - params:
          force_pole_rad_per_s: 31.3069
          kp_stiffness_ratio: 0.0846484
        score:
          within_band_pct: 29.851
          rmse_n: 1.4034
          still_rmse_n: 0.0705
      - params:
          force_pole_rad_per_s: 55.1224
          kp_stiffness_ratio: 0.0331695
        score:
          within_band_pct: 27.364
          rmse_n: 2.2493
          still_rmse_n: 0.0992
      - params:
          force_pole_rad_per_s: 5.15758
          kp_stiffness_ratio: 0.21567
        score:
          within_band_pct: 4.432
          rmse_n: 4.0814
          still_rmse_n: 0.0947
      - params:
          force_pole_rad_per_s: 3.62587
          kp_stiffness_ratio: 0.0163003
        score:
          within_band_pct: 1.623
          rmse_n: 4.6935
          still_rmse_n: 0.029
      - params:
          force_pole_rad_per_s: 40.4412
          kp_stiffness_ratio: 0.0662544
        score:
          within_band_pct: 32.194
          rmse_n: 1.4333
          still_rmse_n: 0.0753
      - params:
          force_pole_rad_per_s: 53.0527
          kp_stiffness_ratio: 0.0935342
        score:
          within_band_pct: 27.169
          rmse_n: 2.336
          still_rmse_n: 0.1185
      - params:
          force_pole_rad_per_s: 27.9216
          kp_stiffness_ratio: 0.3
        score:
          within_band_pct: 28.247
          rmse_n: 1.6323
          still_rmse_n: 0.1803
      - params:
          force_pole_rad_per_s: 28.407
          kp_stiffness_ratio: 0.045906
        score:
          within_band_pct: 27.065
          rmse_n: 1.6484
          still_rmse_n: 0.0615
      - params:
          force_pole_rad_per_s: 33.259
          kp_stiffness_ratio: 0.0830172
        score:
          within_band_pct: 31.237
          rmse_n: 1.3435
          still_rmse_n: 0.0664
      - params:
          force_pole_rad_per_s: 43.0895
          kp_stiffness_ratio: 0.0533412
        score:
          within_band_pct: 30.591
          rmse_n: 1.577
          still_rmse_n: 0.0856
      - params:
          force_pole_rad_per_s: 39.8415
          kp_stiffness_ratio: 0.129773
        score:
          within_band_pct: 30.532
          rmse_n: 1.601
          still_rmse_n: 0.1159
      - params:
          force_pole_rad_per_s: 25.6314
          kp_stiffness_ratio: 0.0918633
        score:
          within_band_pct: 25.804
          rmse_n: 1.7202
          still_rmse_n: 0.0701
  avic:
    params:
      mass_kg: 0.118566
      damping_n_s_per_m: 80.0621
      update_rate: 0.000644456
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --randomize wide --out toolkit/evaluation/configs/baselines_wide.yaml
      date: 2026-12-14 06:37 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 24 random draws of `wide` (each episode its own draw of every randomised term; its period and command
        latency pinned, so its breaths are its own and the baselines are told its latency), rigid tool; 2 breaths
        per episode, the first not scored
      seeds:
      - 0
      cycles: 2
      wall_s: 381.1
      designed:
        within_band_pct: 20.098
        rmse_n: 1.9736
        still_rmse_n: 0.0466
      chosen:
        within_band_pct: 31.318
        rmse_n: 1.5527
        still_rmse_n: 0.077
      candidates:
      - params:
          mass_kg: 1.0
          damping_n_s_per_m: 200.0
          update_rate: 0.005
        score:
          within_band_pct: 20.098
          rmse_n: 1.9736
          still_rmse_n: 0.0466
      - params:
          mass_kg: 0.648343
          damping_n_s_per_m: 41.5189
          update_rate: 0.0195172
        score:
          within_band_pct: 15.848
          rmse_n: 3.8832
          still_rmse_n: null
      - params:
          mass_kg: 6.8743
          damping_n_s_per_m: 1122.23
          update_rate: 0.000174163
        score:
          within_band_pct: 1.562
          rmse_n: 4.7112
          still_rmse_n: 0.082
      - params:
          mass_kg: 0.118566
          damping_n_s_per_m: 80.0621
          update_rate: 0.000644456
        score:
          within_band_pct: 31.318
          rmse_n: 1.5527
          still_rmse_n: 0.077
      - params:
          mass_kg: 3.11247
          damping_n_s_per_m: 400.987
          update_rate: 0.00688424
        score:
          within_band_pct: 10.057
          rmse_n: 3.1724
          still_rmse_n: 0.0448
      - params:
          mass_kg: 2.04325
          damping_n_s_per_m: 1558.85
          update_rate: 0.00160015
        score:
          within_band_pct: 0.428
          rmse_n: 4.9372
          still_rmse_n: 0.655
      - params:
          mass_kg: 1.04059
          damping_n_s_per_m: 143.709
          update_rate: 0.0560253
        score:
          within_band_pct: 22.292
          rmse_n: 3.1531
          still_rmse_n: null
      - params:
          mass_kg: 0.330722
          damping_n_s_per_m: 303.563
          update_rate: 0.00497448
        score:
          within_band_pct: 13.664
          rmse_n: 2.7036
          still_rmse_n: 0.0384
      - params:
          mass_kg: 0.1
          damping_n_s_per_m: 200.435
          update_rate: 0.000396234
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: null
      - params:
          mass_kg: 0.1
          damping_n_s_per_m: 52.7648
          update_rate: 0.000507408
        score:
          within_band_pct: 27.009
          rmse_n: 2.4981
          still_rmse_n: 0.106
      - params:
          mass_kg: 0.118246
          damping_n_s_per_m: 108.112
          update_rate: 0.000422715
        score:
          within_band_pct: 28.343
          rmse_n: 1.4142
          still_rmse_n: 0.0781
      - params:
          mass_kg: 0.108845
          damping_n_s_per_m: 46.0013
          update_rate: 0.000363892
        score:
          within_band_pct: 26.494
          rmse_n: 2.7228
          still_rmse_n: 0.1036
      - params:
          mass_kg: 0.421816
          damping_n_s_per_m: 120.318
          update_rate: 0.000375635
        score:
          within_band_pct: 27.671
          rmse_n: 1.5049
          still_rmse_n: 0.0593
      - params:
          mass_kg: 0.1
          damping_n_s_per_m: 54.6611
          update_rate: 0.000634872
        score:
          within_band_pct: 27.2
          rmse_n: 2.433
          still_rmse_n: 0.11
      - params:
          mass_kg: 0.120478
          damping_n_s_per_m: 59.836
          update_rate: 0.000264985
        score:
          within_band_pct: 27.393
          rmse_n: 2.3691
          still_rmse_n: 0.0962
      - params:
          mass_kg: 0.228264
          damping_n_s_per_m: 95.536
          update_rate: 0.000497534
        score:
          within_band_pct: 29.705
          rmse_n: 1.488
          still_rmse_n: 0.0678
  explicit_force:
    params:
      kp_m_per_n: 1.83148e-05
      kd_m_s_per_n: 1.24761e-09
      rate_compensation_m: 5.32245e-07
      error_compensation_m: 2.72698e-06
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --randomize wide --out toolkit/evaluation/configs/baselines_wide.yaml
      date: 2026-12-14 06:37 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 24 random draws of `wide` (each episode its own draw of every randomised term; its period and command
        latency pinned, so its breaths are its own and the baselines are told its latency), rigid tool; 2 breaths
        per episode, the first not scored
      seeds:
      - 0
      cycles: 2
      wall_s: 381.1
      designed:
        within_band_pct: 15.921
        rmse_n: 2.7992
        still_rmse_n: 0.0444
      chosen:
        within_band_pct: 31.544
        rmse_n: 1.3779
        still_rmse_n: 0.0735
      candidates:
      - params:
          kp_m_per_n: 9.5e-06
          kd_m_s_per_n: 1.6e-08
          rate_compensation_m: 2.0e-07
          error_compensation_m: 2.0e-07
        score:
          within_band_pct: 15.921
          rmse_n: 2.7992
          still_rmse_n: 0.0444
      - params:
          kp_m_per_n: 6.85422e-06
          kd_m_s_per_n: 6.78656e-08
          rate_compensation_m: 3.01137e-07
          error_compensation_m: 2.54734e-06
        score:
          within_band_pct: 14.414
          rmse_n: 3.1561
          still_rmse_n: 0.0624
      - params:
          kp_m_per_n: 1.49057e-05
          kd_m_s_per_n: 1.68952e-08
          rate_compensation_m: 4.54056e-07
          error_compensation_m: 2.73462e-06
        score:
          within_band_pct: 29.134
          rmse_n: 1.5926
          still_rmse_n: 0.0804
      - params:
          kp_m_per_n: 3.59826e-06
          kd_m_s_per_n: 3.12767e-08
          rate_compensation_m: 2.98991e-06
          error_compensation_m: 1.61815e-06
        score:
          within_band_pct: 5.131
          rmse_n: 4.3172
          still_rmse_n: 0.0541
      - params:
          kp_m_per_n: 9.68612e-06
          kd_m_s_per_n: 3.50119e-09
          rate_compensation_m: 2.08419e-06
          error_compensation_m: 2.09199e-06
        score:
          within_band_pct: 19.111
          rmse_n: 2.5866
          still_rmse_n: 0.059
      - params:
          kp_m_per_n: 2.21691e-06
          kd_m_s_per_n: 1.40461e-09
          rate_compensation_m: 1.71211e-06
          error_compensation_m: 5.63976e-07
        score:
          within_band_pct: 2.523
          rmse_n: 4.488
          still_rmse_n: 0.0363
      - params:
          kp_m_per_n: 1.10107e-06
          kd_m_s_per_n: 8.8841e-07
          rate_compensation_m: 1.20529e-06
          error_compensation_m: 1.14338e-06
        score:
          within_band_pct: 3.343
          rmse_n: 4.3619
          still_rmse_n: 1.0904
      - params:
          kp_m_per_n: 3.91329e-05
          kd_m_s_per_n: 3.46411e-07
          rate_compensation_m: 2.46354e-06
          error_compensation_m: 3.68872e-07
        score:
          within_band_pct: 18.326
          rmse_n: 2.9275
          still_rmse_n: 0.4951
      - params:
          kp_m_per_n: 1.37405e-05
          kd_m_s_per_n: 1.17193e-08
          rate_compensation_m: 0.0
          error_compensation_m: 2.76931e-06
        score:
          within_band_pct: 27.938
          rmse_n: 1.6857
          still_rmse_n: 0.0659
      - params:
          kp_m_per_n: 1.00426e-05
          kd_m_s_per_n: 8.45195e-09
          rate_compensation_m: 2.61977e-07
          error_compensation_m: 2.95431e-06
        score:
          within_band_pct: 20.875
          rmse_n: 2.4429
          still_rmse_n: 0.0591
      - params:
          kp_m_per_n: 9.67891e-06
          kd_m_s_per_n: 6.27303e-09
          rate_compensation_m: 6.46012e-07
          error_compensation_m: 2.96093e-06
        score:
          within_band_pct: 20.347
          rmse_n: 2.4442
          still_rmse_n: 0.0613
      - params:
          kp_m_per_n: 1.04647e-05
          kd_m_s_per_n: 2.49162e-08
          rate_compensation_m: 3.66566e-07
          error_compensation_m: 2.825e-06
        score:
          within_band_pct: 22.102
          rmse_n: 2.2753
          still_rmse_n: 0.0645
      - params:
          kp_m_per_n: 9.36137e-06
          kd_m_s_per_n: 3.00352e-08
          rate_compensation_m: 8.15034e-07
          error_compensation_m: 2.92574e-06
        score:
          within_band_pct: 19.595
          rmse_n: 2.5746
          still_rmse_n: 0.0609
      - params:
          kp_m_per_n: 1.83148e-05
          kd_m_s_per_n: 1.24761e-09
          rate_compensation_m: 5.32245e-07
          error_compensation_m: 2.72698e-06
        score:
          within_band_pct: 31.544
          rmse_n: 1.3779
          still_rmse_n: 0.0735
      - params:
          kp_m_per_n: 1.41187e-05
          kd_m_s_per_n: 1.09292e-08
          rate_compensation_m: 4.70666e-07
          error_compensation_m: 2.85825e-06
        score:
          within_band_pct: 28.26
          rmse_n: 1.6505
          still_rmse_n: 0.0635
      - params:
          kp_m_per_n: 1.35236e-05
          kd_m_s_per_n: 1.22677e-08
          rate_compensation_m: 8.22982e-07
          error_compensation_m: 2.40301e-06
        score:
          within_band_pct: 26.946
          rmse_n: 1.7201
          still_rmse_n: 0.0612
