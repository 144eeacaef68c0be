# Gains tuned by `baxter-dac tune` (dac at 1000 Hz): best trial 36
# of study 'dac-1000hz-seed1' (400 trials in the study). Objective (worst max|e| after 1.5 s + penalties over the
# training set tune_train_1khz_wide_2kg_noise, tune_train_1khz_sweep_friction_2x): 0.0619 deg. Command:
#   baxter-dac tune --controller dac --rate 1000 --trials 1200 --patience 400 --seed 1 --jobs 1 --out runs/tune-shipped/dac-1000hz-seed1 --study dac-1000hz-seed1 --no-progress --no-figures --warm-start runs/tune-shipped/warm-starts-1000hz/dac.yaml
# ROS 2 parameter file: --params-file this file, or a scenario's gains_file (absolute path accepted).
# WARNING: no trial met the robustness constraints; these are the best infeasible gains.
/**:
  ros__parameters:
    dac:
      alpha1: [0.169177, 0.169177, 0.0149267, 0.0149267, 0.00168089, 0.00168089, 0.00168089]
      alpha2: [1.9045e-05, 1.9045e-05, 2.04488e-05, 2.04488e-05, 0.000592458, 0.000592458, 0.000592458]
      beta1: [0.00510774, 0.00510774, 0.000450662, 0.000450662, 5.07492e-05, 5.07492e-05, 5.07492e-05]
      beta2: [2.64102e-06, 2.64102e-06, 2.83568e-06, 2.83568e-06, 8.21576e-05, 8.21576e-05, 8.21576e-05]
      delta: [43566.7, 45244.9, 42782.7, 63973.4, 17554.6, 24768.1, 16252.8]
      f0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      gamma1: [1.50669e-06, 1.50669e-06, 3.15074e-06, 3.15074e-06, 0.000133819, 0.000133819, 0.000133819]
      gamma2: [1.38872e-06, 1.38872e-06, 1.46956e-05, 1.46956e-05, 1.27659e-05, 1.27659e-05, 1.27659e-05]
      k1_0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      k2_0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      lambda1: [3.35994e-08, 3.35994e-08, 7.0262e-08, 7.0262e-08, 2.98419e-06, 2.98419e-06, 2.98419e-06]
      lambda2: [4.37484e-07, 4.37484e-07, 4.62952e-06, 4.62952e-06, 4.02162e-06, 4.02162e-06, 4.02162e-06]
      p2: [2.00247, 2.00247, 0.333421, 0.333421, 0.191219, 0.191219, 0.191219]
      p3: [0.156865, 0.156865, 0.0547447, 0.0547447, 0.0555902, 0.0555902, 0.0555902]
      rho: [487.088, 505.85, 416.226, 622.387, 147.956, 208.754, 136.984]
      z1_0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      z2_0: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
