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
      date: 2026-12-13 07:04 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 309.2
      designed:
        within_band_pct: 51.768
        rmse_n: 1.9787
      chosen:
        within_band_pct: 51.768
        rmse_n: 1.9787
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
          within_band_pct: 51.768
          rmse_n: 1.9787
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
          within_band_pct: 12.273
          rmse_n: 3.1785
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
          within_band_pct: 30.988
          rmse_n: 0.9003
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
          within_band_pct: 0.056
          rmse_n: 5.0018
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
          within_band_pct: 24.964
          rmse_n: 1.5299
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
          within_band_pct: 31.009
          rmse_n: 2.1596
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
          within_band_pct: 32.526
          rmse_n: 2.316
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
          within_band_pct: 32.416
          rmse_n: 2.141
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
          within_band_pct: 29.228
          rmse_n: 2.1837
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
          within_band_pct: 15.366
          rmse_n: 2.4064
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
          within_band_pct: 36.72
          rmse_n: 2.0813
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
          within_band_pct: 18.764
          rmse_n: 2.7677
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
          within_band_pct: 30.506
          rmse_n: 2.1611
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
          within_band_pct: 29.004
          rmse_n: 2.251
  pi:
    params:
      force_pole_rad_per_s: 33.259
      kp_stiffness_ratio: 0.0830172
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out toolkit/evaluation/configs/baselines.yaml
      date: 2026-12-13 07:04 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 309.2
      designed:
        within_band_pct: 10.397
        rmse_n: 2.3879
      chosen:
        within_band_pct: 21.319
        rmse_n: 1.4801
      candidates:
      - params:
          force_pole_rad_per_s: 18.0
          kp_stiffness_ratio: 0.03
        score:
          within_band_pct: 10.397
          rmse_n: 2.3879
      - params:
          force_pole_rad_per_s: 25.2891
          kp_stiffness_ratio: 0.069515
        score:
          within_band_pct: 15.789
          rmse_n: 1.6944
      - params:
          force_pole_rad_per_s: 11.544
          kp_stiffness_ratio: 0.00820846
        score:
          within_band_pct: 4.146
          rmse_n: 3.9699
      - params:
          force_pole_rad_per_s: 10.3335
          kp_stiffness_ratio: 0.00360314
        score:
          within_band_pct: 2.307
          rmse_n: 4.4043
      - params:
          force_pole_rad_per_s: 31.3069
          kp_stiffness_ratio: 0.0846484
        score:
          within_band_pct: 21.111
          rmse_n: 1.4468
      - params:
          force_pole_rad_per_s: 55.1224
          kp_stiffness_ratio: 0.0331695
        score:
          within_band_pct: 12.625
          rmse_n: 3.6452
      - params:
          force_pole_rad_per_s: 5.15758
          kp_stiffness_ratio: 0.21567
        score:
          within_band_pct: 1.961
          rmse_n: 4.6617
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
          within_band_pct: 19.064
          rmse_n: 2.3599
      - params:
          force_pole_rad_per_s: 53.0527
          kp_stiffness_ratio: 0.0935342
        score:
          within_band_pct: 12.537
          rmse_n: 3.6609
      - params:
          force_pole_rad_per_s: 27.9216
          kp_stiffness_ratio: 0.3
        score:
          within_band_pct: 21.174
          rmse_n: 1.7954
      - params:
          force_pole_rad_per_s: 28.407
          kp_stiffness_ratio: 0.045906
        score:
          within_band_pct: 17.705
          rmse_n: 1.5582
      - params:
          force_pole_rad_per_s: 33.259
          kp_stiffness_ratio: 0.0830172
        score:
          within_band_pct: 21.319
          rmse_n: 1.4801
      - params:
          force_pole_rad_per_s: 43.0895
          kp_stiffness_ratio: 0.0533412
        score:
          within_band_pct: 18.146
          rmse_n: 2.4781
      - params:
          force_pole_rad_per_s: 39.8415
          kp_stiffness_ratio: 0.129773
        score:
          within_band_pct: 19.154
          rmse_n: 2.4811
      - params:
          force_pole_rad_per_s: 25.6314
          kp_stiffness_ratio: 0.0918633
        score:
          within_band_pct: 16.215
          rmse_n: 1.6517
  avic:
    params:
      mass_kg: 0.442236
      damping_n_s_per_m: 103.942
      update_rate: 0.0119999
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out toolkit/evaluation/configs/baselines.yaml
      date: 2026-12-13 07:04 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 309.2
      designed:
        within_band_pct: 18.267
        rmse_n: 1.4388
      chosen:
        within_band_pct: 44.432
        rmse_n: 1.7571
      candidates:
      - params:
          mass_kg: 1.0
          damping_n_s_per_m: 200.0
          update_rate: 0.005
        score:
          within_band_pct: 18.267
          rmse_n: 1.4388
      - params:
          mass_kg: 0.648343
          damping_n_s_per_m: 41.5189
          update_rate: 0.0195172
        score:
          within_band_pct: 28.936
          rmse_n: 3.4722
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
          within_band_pct: 18.581
          rmse_n: 2.5203
      - params:
          mass_kg: 3.11247
          damping_n_s_per_m: 400.987
          update_rate: 0.00688424
        score:
          within_band_pct: 10.644
          rmse_n: 2.4616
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
          within_band_pct: 16.542
          rmse_n: 3.5724
      - params:
          mass_kg: 0.330722
          damping_n_s_per_m: 303.563
          update_rate: 0.00497448
        score:
          within_band_pct: 11.473
          rmse_n: 2.227
      - params:
          mass_kg: 0.442236
          damping_n_s_per_m: 103.942
          update_rate: 0.0119999
        score:
          within_band_pct: 44.432
          rmse_n: 1.7571
      - params:
          mass_kg: 0.526248
          damping_n_s_per_m: 40.0
          update_rate: 0.0153668
        score:
          within_band_pct: 22.51
          rmse_n: 3.5166
      - params:
          mass_kg: 0.646591
          damping_n_s_per_m: 56.0649
          update_rate: 0.0128018
        score:
          within_band_pct: 29.187
          rmse_n: 3.4766
      - params:
          mass_kg: 0.595182
          damping_n_s_per_m: 40.0
          update_rate: 0.0110204
        score:
          within_band_pct: 28.969
          rmse_n: 3.4733
      - params:
          mass_kg: 2.30657
          damping_n_s_per_m: 62.3951
          update_rate: 0.011376
        score:
          within_band_pct: 28.252
          rmse_n: 3.482
      - params:
          mass_kg: 0.350208
          damping_n_s_per_m: 40.0
          update_rate: 0.019227
        score:
          within_band_pct: 21.129
          rmse_n: 3.5319
      - params:
          mass_kg: 0.658795
          damping_n_s_per_m: 40.0
          update_rate: 0.00802502
        score:
          within_band_pct: 28.957
          rmse_n: 3.4786
      - params:
          mass_kg: 1.24819
          damping_n_s_per_m: 49.5435
          update_rate: 0.0150677
        score:
          within_band_pct: 29.406
          rmse_n: 3.4716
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
      date: 2026-12-13 07:04 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 309.2
      designed:
        within_band_pct: 10.62
        rmse_n: 2.4337
      chosen:
        within_band_pct: 19.85
        rmse_n: 1.7242
      candidates:
      - params:
          kp_m_per_n: 9.5e-06
          kd_m_s_per_n: 1.6e-08
          rate_compensation_m: 2.0e-07
          error_compensation_m: 2.0e-07
        score:
          within_band_pct: 10.62
          rmse_n: 2.4337
      - params:
          kp_m_per_n: 6.85422e-06
          kd_m_s_per_n: 6.78656e-08
          rate_compensation_m: 3.01137e-07
          error_compensation_m: 2.54734e-06
        score:
          within_band_pct: 8.826
          rmse_n: 3.0159
      - params:
          kp_m_per_n: 1.49057e-05
          kd_m_s_per_n: 1.68952e-08
          rate_compensation_m: 4.54056e-07
          error_compensation_m: 2.73462e-06
        score:
          within_band_pct: 18.591
          rmse_n: 1.5003
      - params:
          kp_m_per_n: 3.59826e-06
          kd_m_s_per_n: 3.12767e-08
          rate_compensation_m: 2.98991e-06
          error_compensation_m: 1.61815e-06
        score:
          within_band_pct: 1.604
          rmse_n: 4.7254
      - params:
          kp_m_per_n: 9.68612e-06
          kd_m_s_per_n: 3.50119e-09
          rate_compensation_m: 2.08419e-06
          error_compensation_m: 2.09199e-06
        score:
          within_band_pct: 12.186
          rmse_n: 2.2276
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
          within_band_pct: 1.284
          rmse_n: 4.7625
      - params:
          kp_m_per_n: 3.91329e-05
          kd_m_s_per_n: 3.46411e-07
          rate_compensation_m: 2.46354e-06
          error_compensation_m: 3.68872e-07
        score:
          within_band_pct: 5.147
          rmse_n: 3.9244
      - params:
          kp_m_per_n: 1.37405e-05
          kd_m_s_per_n: 1.17193e-08
          rate_compensation_m: 0.0
          error_compensation_m: 2.76931e-06
        score:
          within_band_pct: 16.811
          rmse_n: 1.5993
      - params:
          kp_m_per_n: 1.00426e-05
          kd_m_s_per_n: 8.45195e-09
          rate_compensation_m: 2.61977e-07
          error_compensation_m: 2.95431e-06
        score:
          within_band_pct: 13.103
          rmse_n: 2.0834
      - params:
          kp_m_per_n: 9.67891e-06
          kd_m_s_per_n: 6.27303e-09
          rate_compensation_m: 6.46012e-07
          error_compensation_m: 2.96093e-06
        score:
          within_band_pct: 13.171
          rmse_n: 2.1528
      - params:
          kp_m_per_n: 1.04647e-05
          kd_m_s_per_n: 2.49162e-08
          rate_compensation_m: 3.66566e-07
          error_compensation_m: 2.825e-06
        score:
          within_band_pct: 13.267
          rmse_n: 2.0281
      - params:
          kp_m_per_n: 9.36137e-06
          kd_m_s_per_n: 3.00352e-08
          rate_compensation_m: 8.15034e-07
          error_compensation_m: 2.92574e-06
        score:
          within_band_pct: 11.968
          rmse_n: 2.2393
      - params:
          kp_m_per_n: 1.83148e-05
          kd_m_s_per_n: 1.24761e-09
          rate_compensation_m: 5.32245e-07
          error_compensation_m: 2.72698e-06
        score:
          within_band_pct: 19.85
          rmse_n: 1.7242
      - params:
          kp_m_per_n: 1.41187e-05
          kd_m_s_per_n: 1.09292e-08
          rate_compensation_m: 4.70666e-07
          error_compensation_m: 2.85825e-06
        score:
          within_band_pct: 17.577
          rmse_n: 1.557
      - params:
          kp_m_per_n: 1.35236e-05
          kd_m_s_per_n: 1.22677e-08
          rate_compensation_m: 8.22982e-07
          error_compensation_m: 2.40301e-06
        score:
          within_band_pct: 16.619
          rmse_n: 1.6388
