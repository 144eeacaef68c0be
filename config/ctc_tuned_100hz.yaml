# Gains tuned by `baxter-dac tune` (ctc at 100 Hz): best feasible trial 411
# of study 'ctc-100hz-seed1' (712 trials in the study). Objective (worst max|e| after 1.5 s + penalties over the
# training set tune_train_wide_2kg, tune_train_sweep_1kg_noise, tune_train_compact_friction_2x, tune_train_wide_noise): 0.3877 deg. Command:
#   baxter-dac tune --controller ctc --rate 100 --trials 1200 --patience 300 --seed 1 --jobs 1 --out runs/tune-shipped/ctc-100hz-seed1 --study ctc-100hz-seed1 --no-progress --no-figures
# ROS 2 parameter file: --params-file this file, or a scenario's gains_file (absolute path accepted).
/**:
  ros__parameters:
    ctc:
      kd: [52.458, 52.458, 55.2705, 55.2705, 103.551, 103.551, 103.551]
      ki: [18349.2, 18349.2, 1010.93, 1010.93, 57848.0, 57848.0, 57848.0]
      kp: [630.311, 630.311, 6267.09, 6267.09, 5283.33, 5283.33, 5283.33]
