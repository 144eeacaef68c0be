# Gains tuned by `baxter-dac tune` (tde at 100 Hz): best trial 139
# of study 'tde-100hz-seed1' (300 trials in the study). Objective (worst max|e| after 1.5 s + penalties over the
# training set tune_train_wide_2kg, tune_train_sweep_1kg_noise, tune_train_compact_friction_2x, tune_train_wide_noise): 0.5994 deg. Command:
#   baxter-dac tune --controller tde --rate 100 --trials 1200 --patience 300 --seed 1 --jobs 1 --out runs/tune-shipped/tde-100hz-seed1 --study tde-100hz-seed1 --no-progress --no-figures
# ROS 2 parameter file: --params-file this file, or a scenario's gains_file (absolute path accepted).
# WARNING: no trial met the robustness constraints; these are the best infeasible gains.
/**:
  ros__parameters:
    tde:
      kd: [20.6667, 20.6667, 41.0463, 41.0463, 110.476, 110.476, 110.476]
      kp: [51.0887, 51.0887, 92.8536, 92.8536, 1333.75, 1333.75, 1333.75]
      mbar_scale: 0.110019
