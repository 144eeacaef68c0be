# Gains tuned by `baxter-dac tune` (pid at 100 Hz): best feasible trial 0
# of study 'pid-100hz-seed0' (301 trials in the study). Objective (worst max|e| after 1.5 s + penalties over the
# training set tune_train_wide_2kg, tune_train_sweep_1kg_noise, tune_train_compact_friction_2x, tune_train_wide_noise): 0.4415 deg. Command:
#   baxter-dac tune --controller pid --rate 100 --trials 1200 --patience 300 --seed 0 --jobs 1 --out runs/tune-shipped/pid-100hz-seed0 --study pid-100hz-seed0 --no-progress --no-figures
# ROS 2 parameter file: --params-file this file, or a scenario's gains_file (absolute path accepted).
/**:
  ros__parameters:
    pid:
      kd: [22.3284, 23.1885, 8.65099, 12.9359, 1.70543, 2.40622, 1.57896]
      ki: [875.523, 909.248, 2433.99, 3639.57, 401.257, 566.142, 371.502]
      kp: [856.49, 889.482, 446.964, 668.35, 250.358, 353.235, 231.793]
