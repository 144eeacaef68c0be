# Gains tuned by `baxter-dac tune` (dac at 100 Hz): best feasible trial 175
# of study 'dac-100hz-seed1' (476 trials in the study). Objective (worst max|e| after 1.5 s + penalties over the
# training set tune_train_wide_2kg, tune_train_sweep_1kg_noise, tune_train_compact_friction_2x, tune_train_wide_noise): 0.3990 deg. Command:
#   baxter-dac tune --controller dac --rate 100 --trials 1200 --patience 300 --seed 1 --jobs 1 --out runs/tune-shipped/dac-100hz-seed1 --study dac-100hz-seed1 --no-progress --no-figures
# ROS 2 parameter file: --params-file this file, or a scenario's gains_file (absolute path accepted).
/**:
  ros__parameters:
    dac:
      alpha1: [0.00905474, 0.00905474, 955.741, 955.741, 0.987684, 0.987684, 0.987684]
      alpha2: [4.92571e-05, 4.92571e-05, 2.36157e-06, 2.36157e-06, 0.000777834, 0.000777834, 0.000777834]
      beta1: [0.0031832, 0.0031832, 335.991, 335.991, 0.34722, 0.34722, 0.34722]
      beta2: [7.08776e-07, 7.08776e-07, 3.39814e-08, 3.39814e-08, 1.11925e-05, 1.11925e-05, 1.11925e-05]
      delta: [115.904, 120.368, 1343.53, 2008.99, 393.323, 554.947, 364.156]
      f0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      gamma1: [7.77755e-05, 7.77755e-05, 0.00212846, 0.00212846, 0.000320899, 0.000320899, 0.000320899]
      gamma2: [0.0694968, 0.0694968, 2.55023e-06, 2.55023e-06, 0.000395634, 0.000395634, 0.000395634]
      k1_0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      k2_0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      lambda1: [7.70261e-07, 7.70261e-07, 2.10795e-05, 2.10795e-05, 3.17807e-06, 3.17807e-06, 3.17807e-06]
      lambda2: [0.0120886, 0.0120886, 4.43597e-07, 4.43597e-07, 6.88182e-05, 6.88182e-05, 6.88182e-05]
      p2: [2.75886, 2.75886, 0.296115, 0.296115, 1.51047, 1.51047, 1.51047]
      p3: [25.0834, 25.0834, 0.331186, 0.331186, 0.617715, 0.617715, 0.617715]
      rho: [1.05278, 1.09334, 13.8932, 20.7746, 3.13385, 4.42161, 2.90146]
      z1_0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      z2_0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
