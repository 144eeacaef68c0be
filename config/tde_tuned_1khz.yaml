# Gains tuned by `baxter-dac tune` (tde at 1000 Hz): best trial 7
# of study 'tde-1000hz-seed1' (400 trials in the study). Objective (worst max|e| after 1.5 s + penalties over the
# training set tune_train_1khz_wide_2kg_noise, tune_train_1khz_sweep_friction_2x): 0.2846 deg. Command:
#   baxter-dac tune --controller tde --rate 1000 --trials 1200 --patience 400 --seed 1 --jobs 1 --out runs/tune-shipped/tde-1000hz-seed1 --study tde-1000hz-seed1 --no-progress --no-figures --warm-start runs/tune-shipped/warm-starts-1000hz/tde.yaml
# ROS 2 parameter file: --params-file this file, or a scenario's gains_file (absolute path accepted).
# WARNING: no trial met the robustness constraints; these are the best infeasible gains.
/**:
  ros__parameters:
    tde:
      kd: [21.5507, 21.5507, 55.1891, 55.1891, 91.1814, 91.1814, 91.1814]
      kp: [26.0413, 26.0413, 186.631, 186.631, 1431.26, 1431.26, 1431.26]
      mbar_scale: 0.0576506
