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
      date: 2026-12-13 15:43 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 198.2
      designed:
        within_band_pct: 66.292
        rmse_n: 1.8035
        still_rmse_n: 0.1016
      chosen:
        within_band_pct: 66.292
        rmse_n: 1.8035
        still_rmse_n: 0.1016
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
          within_band_pct: 66.292
          rmse_n: 1.8035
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
          within_band_pct: 66.165
          rmse_n: 1.8673
          still_rmse_n: 0.129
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
          within_band_pct: 28.599
          rmse_n: 0.8439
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
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.0888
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
          within_band_pct: 25.542
          rmse_n: 1.0804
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
          within_band_pct: 60.693
          rmse_n: 0.4954
          still_rmse_n: 0.1125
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
          still_rmse_n: 0.2478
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
          within_band_pct: 58.85
          rmse_n: 1.867
          still_rmse_n: 0.1174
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
          within_band_pct: 31.231
          rmse_n: 2.0834
          still_rmse_n: 0.0936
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
          within_band_pct: 35.984
          rmse_n: 2.024
          still_rmse_n: 0.1043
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
          within_band_pct: 14.957
          rmse_n: 2.4153
          still_rmse_n: 0.101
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
          within_band_pct: 47.134
          rmse_n: 1.951
          still_rmse_n: 0.1033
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
          within_band_pct: 33.696
          rmse_n: 2.0385
          still_rmse_n: 0.1139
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
          within_band_pct: 29.203
          rmse_n: 2.0892
          still_rmse_n: 0.0947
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
          within_band_pct: 40.165
          rmse_n: 2.0254
          still_rmse_n: 0.0997
  pi:
    params:
      force_pole_rad_per_s: 60.0
      kp_stiffness_ratio: 0.0508516
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out toolkit/evaluation/configs/baselines.yaml
      date: 2026-12-13 15:43 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 198.2
      designed:
        within_band_pct: 9.757
        rmse_n: 2.3715
        still_rmse_n: 0.0438
      chosen:
        within_band_pct: 35.46
        rmse_n: 0.7128
        still_rmse_n: 0.1036
      candidates:
      - params:
          force_pole_rad_per_s: 18.0
          kp_stiffness_ratio: 0.03
        score:
          within_band_pct: 9.757
          rmse_n: 2.3715
          still_rmse_n: 0.0438
      - params:
          force_pole_rad_per_s: 25.2891
          kp_stiffness_ratio: 0.069515
        score:
          within_band_pct: 14.187
          rmse_n: 1.6343
          still_rmse_n: 0.0623
      - params:
          force_pole_rad_per_s: 11.544
          kp_stiffness_ratio: 0.00820846
        score:
          within_band_pct: 3.272
          rmse_n: 4.1181
          still_rmse_n: 0.0339
      - params:
          force_pole_rad_per_s: 10.3335
          kp_stiffness_ratio: 0.00360314
        score:
          within_band_pct: 2.311
          rmse_n: 4.4037
          still_rmse_n: 0.0319
      - params:
          force_pole_rad_per_s: 31.3069
          kp_stiffness_ratio: 0.0846484
        score:
          within_band_pct: 17.806
          rmse_n: 1.3052
          still_rmse_n: 0.0704
      - params:
          force_pole_rad_per_s: 55.1224
          kp_stiffness_ratio: 0.0331695
        score:
          within_band_pct: 31.023
          rmse_n: 0.7851
          still_rmse_n: 0.0911
      - params:
          force_pole_rad_per_s: 5.15758
          kp_stiffness_ratio: 0.21567
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.0901
      - params:
          force_pole_rad_per_s: 3.62587
          kp_stiffness_ratio: 0.0163003
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.029
      - params:
          force_pole_rad_per_s: 60.0
          kp_stiffness_ratio: 0.0259618
        score:
          within_band_pct: 33.956
          rmse_n: 0.7281
          still_rmse_n: 0.0937
      - params:
          force_pole_rad_per_s: 60.0
          kp_stiffness_ratio: 0.0366514
        score:
          within_band_pct: 35.136
          rmse_n: 0.7217
          still_rmse_n: 0.1036
      - params:
          force_pole_rad_per_s: 49.1619
          kp_stiffness_ratio: 0.119171
        score:
          within_band_pct: 29.59
          rmse_n: 0.8152
          still_rmse_n: 0.1358
      - params:
          force_pole_rad_per_s: 50.0165
          kp_stiffness_ratio: 0.0179883
        score:
          within_band_pct: 27.052
          rmse_n: 0.8747
          still_rmse_n: 0.0827
      - params:
          force_pole_rad_per_s: 58.5595
          kp_stiffness_ratio: 0.0325303
        score:
          within_band_pct: 33.432
          rmse_n: 0.7409
          still_rmse_n: 0.0988
      - params:
          force_pole_rad_per_s: 60.0
          kp_stiffness_ratio: 0.0209017
        score:
          within_band_pct: 33.937
          rmse_n: 0.7311
          still_rmse_n: 0.1007
      - params:
          force_pole_rad_per_s: 60.0
          kp_stiffness_ratio: 0.0508516
        score:
          within_band_pct: 35.46
          rmse_n: 0.7128
          still_rmse_n: 0.1036
      - params:
          force_pole_rad_per_s: 45.1295
          kp_stiffness_ratio: 0.0359966
        score:
          within_band_pct: 25.0
          rmse_n: 0.9516
          still_rmse_n: 0.0808
  avic:
    params:
      mass_kg: 0.1
      damping_n_s_per_m: 54.6611
      update_rate: 0.000634872
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out toolkit/evaluation/configs/baselines.yaml
      date: 2026-12-13 15:43 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 198.2
      designed:
        within_band_pct: 19.119
        rmse_n: 1.397
        still_rmse_n: 0.0466
      chosen:
        within_band_pct: 42.272
        rmse_n: 0.6357
        still_rmse_n: 0.1049
      candidates:
      - params:
          mass_kg: 1.0
          damping_n_s_per_m: 200.0
          update_rate: 0.005
        score:
          within_band_pct: 19.119
          rmse_n: 1.397
          still_rmse_n: 0.0466
      - params:
          mass_kg: 0.648343
          damping_n_s_per_m: 41.5189
          update_rate: 0.0195172
        score:
          within_band_pct: 33.333
          rmse_n: 3.3729
          still_rmse_n: null
      - params:
          mass_kg: 6.8743
          damping_n_s_per_m: 1122.23
          update_rate: 0.000174163
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.082
      - params:
          mass_kg: 0.118566
          damping_n_s_per_m: 80.0621
          update_rate: 0.000644456
        score:
          within_band_pct: 26.434
          rmse_n: 0.9207
          still_rmse_n: 0.0751
      - params:
          mass_kg: 3.11247
          damping_n_s_per_m: 400.987
          update_rate: 0.00688424
        score:
          within_band_pct: 11.014
          rmse_n: 2.4375
          still_rmse_n: 0.0448
      - params:
          mass_kg: 2.04325
          damping_n_s_per_m: 1558.85
          update_rate: 0.00160015
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.655
      - params:
          mass_kg: 1.04059
          damping_n_s_per_m: 143.709
          update_rate: 0.0560253
        score:
          within_band_pct: 32.919
          rmse_n: 3.3895
          still_rmse_n: null
      - params:
          mass_kg: 0.330722
          damping_n_s_per_m: 303.563
          update_rate: 0.00497448
        score:
          within_band_pct: 11.071
          rmse_n: 2.35
          still_rmse_n: 0.0391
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
          within_band_pct: 41.346
          rmse_n: 1.0858
          still_rmse_n: 0.1183
      - params:
          mass_kg: 0.118246
          damping_n_s_per_m: 108.112
          update_rate: 0.000422715
        score:
          within_band_pct: 19.363
          rmse_n: 1.2533
          still_rmse_n: 0.0766
      - params:
          mass_kg: 0.108845
          damping_n_s_per_m: 46.0013
          update_rate: 0.000363892
        score:
          within_band_pct: 35.046
          rmse_n: 2.0289
          still_rmse_n: 0.1092
      - params:
          mass_kg: 0.421816
          damping_n_s_per_m: 120.318
          update_rate: 0.000375635
        score:
          within_band_pct: 17.231
          rmse_n: 1.3965
          still_rmse_n: 0.0593
      - params:
          mass_kg: 0.1
          damping_n_s_per_m: 54.6611
          update_rate: 0.000634872
        score:
          within_band_pct: 42.272
          rmse_n: 0.6357
          still_rmse_n: 0.1049
      - params:
          mass_kg: 0.120478
          damping_n_s_per_m: 59.836
          update_rate: 0.000264985
        score:
          within_band_pct: 36.779
          rmse_n: 0.7028
          still_rmse_n: 0.0937
      - params:
          mass_kg: 0.228264
          damping_n_s_per_m: 95.536
          update_rate: 0.000497534
        score:
          within_band_pct: 21.218
          rmse_n: 1.1042
          still_rmse_n: 0.068
  explicit_force:
    params:
      kp_m_per_n: 3.70668e-05
      kd_m_s_per_n: 2.24088e-07
      rate_compensation_m: 2.48014e-06
      error_compensation_m: 4.92507e-07
    tuning:
      method: 'two-round random search, seed 0: the designed defaults + 7 Latin-hypercube samples of the search
        space, then 8 Gaussian perturbations (σ = 0.1 of each range) of round 1''s best'
      command: auscult tune-baselines --out toolkit/evaluation/configs/baselines.yaml
      date: 2026-12-13 15:43 UTC
      budget_parameter_sets: 16
      objective: 'max mean % of settled steps within ±0.5 N (early ends count as out), ties: min mean RMSE, among
        sets holding the still paper chest within 0.6 N RMSE'
      scenarios: 'paper grid: 9 scenarios (stiffness × period), ±1 cm, 5 N, 35 ms latency, 0.3 N F/T noise; 2 breaths
        per episode, the first not scored'
      seeds:
      - 0
      cycles: 2
      wall_s: 198.2
      designed:
        within_band_pct: 9.753
        rmse_n: 2.4156
        still_rmse_n: 0.0445
      chosen:
        within_band_pct: 43.65
        rmse_n: 0.6924
        still_rmse_n: 0.2563
      candidates:
      - params:
          kp_m_per_n: 9.5e-06
          kd_m_s_per_n: 1.6e-08
          rate_compensation_m: 2.0e-07
          error_compensation_m: 2.0e-07
        score:
          within_band_pct: 9.753
          rmse_n: 2.4156
          still_rmse_n: 0.0445
      - params:
          kp_m_per_n: 6.85422e-06
          kd_m_s_per_n: 6.78656e-08
          rate_compensation_m: 3.01137e-07
          error_compensation_m: 2.54734e-06
        score:
          within_band_pct: 7.613
          rmse_n: 3.3751
          still_rmse_n: 0.0606
      - params:
          kp_m_per_n: 1.49057e-05
          kd_m_s_per_n: 1.68952e-08
          rate_compensation_m: 4.54056e-07
          error_compensation_m: 2.73462e-06
        score:
          within_band_pct: 19.77
          rmse_n: 1.4005
          still_rmse_n: 0.0816
      - params:
          kp_m_per_n: 3.59826e-06
          kd_m_s_per_n: 3.12767e-08
          rate_compensation_m: 2.98991e-06
          error_compensation_m: 1.61815e-06
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.0458
      - params:
          kp_m_per_n: 9.68612e-06
          kd_m_s_per_n: 3.50119e-09
          rate_compensation_m: 2.08419e-06
          error_compensation_m: 2.09199e-06
        score:
          within_band_pct: 12.801
          rmse_n: 2.1973
          still_rmse_n: 0.0564
      - params:
          kp_m_per_n: 2.21691e-06
          kd_m_s_per_n: 1.40461e-09
          rate_compensation_m: 1.71211e-06
          error_compensation_m: 5.63976e-07
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.0363
      - params:
          kp_m_per_n: 1.10107e-06
          kd_m_s_per_n: 8.8841e-07
          rate_compensation_m: 1.20529e-06
          error_compensation_m: 1.14338e-06
        score:
          within_band_pct: 0.0
          rmse_n: 5.0
          still_rmse_n: 0.9111
      - params:
          kp_m_per_n: 3.91329e-05
          kd_m_s_per_n: 3.46411e-07
          rate_compensation_m: 2.46354e-06
          error_compensation_m: 3.68872e-07
        score:
          within_band_pct: 31.24
          rmse_n: 2.1208
          still_rmse_n: 0.3224
      - params:
          kp_m_per_n: 3.60737e-05
          kd_m_s_per_n: 2.40288e-07
          rate_compensation_m: 1.58272e-06
          error_compensation_m: 4.03571e-07
        score:
          within_band_pct: 30.671
          rmse_n: 1.6587
          still_rmse_n: 0.2885
      - params:
          kp_m_per_n: 2.63654e-05
          kd_m_s_per_n: 1.73295e-07
          rate_compensation_m: 2.27146e-06
          error_compensation_m: 5.88563e-07
        score:
          within_band_pct: 28.428
          rmse_n: 0.8816
          still_rmse_n: 0.1541
      - params:
          kp_m_per_n: 2.54107e-05
          kd_m_s_per_n: 1.2862e-07
          rate_compensation_m: 2.65549e-06
          error_compensation_m: 5.95183e-07
        score:
          within_band_pct: 27.311
          rmse_n: 0.9084
          still_rmse_n: 0.1372
      - params:
          kp_m_per_n: 2.74736e-05
          kd_m_s_per_n: 5.10871e-07
          rate_compensation_m: 2.37605e-06
          error_compensation_m: 4.5926e-07
        score:
          within_band_pct: 25.303
          rmse_n: 1.4682
          still_rmse_n: 0.71
      - params:
          kp_m_per_n: 2.4577e-05
          kd_m_s_per_n: 6.15829e-07
          rate_compensation_m: 2.82451e-06
          error_compensation_m: 5.59994e-07
        score:
          within_band_pct: 20.63
          rmse_n: 1.6341
          still_rmse_n: 0.7551
      - params:
          kp_m_per_n: 4.0e-05
          kd_m_s_per_n: 2.55805e-08
          rate_compensation_m: 2.54172e-06
          error_compensation_m: 3.61238e-07
        score:
          within_band_pct: 31.328
          rmse_n: 2.0604
          still_rmse_n: 0.1899
      - params:
          kp_m_per_n: 3.70668e-05
          kd_m_s_per_n: 2.24088e-07
          rate_compensation_m: 2.48014e-06
          error_compensation_m: 4.92507e-07
        score:
          within_band_pct: 43.65
          rmse_n: 0.6924
          still_rmse_n: 0.2563
      - params:
          kp_m_per_n: 3.55044e-05
          kd_m_s_per_n: 2.51533e-07
          rate_compensation_m: 2.83246e-06
          error_compensation_m: 3.72619e-08
        score:
          within_band_pct: 27.177
          rmse_n: 2.127
          still_rmse_n: 0.3068
