# Gains tuned by `baxter-dac tune` (pid at 1000 Hz): best feasible trial 152
# of study 'pid-1000hz-seed1' (553 trials in the study). Objective (worst max|e| after 1.5 s + penalties over the
# training set tune_train_1khz_wide_2kg_noise, tune_train_1khz_sweep_friction_2x): 0.2182 deg. Command:
#   baxter-dac tune --controller pid --rate 1000 --trials 1200 --patience 400 --seed 1 --jobs 1 --out runs/tune-shipped/pid-1000hz-seed1 --study pid-1000hz-seed1 --no-progress --no-figures --warm-start runs/tune-shipped/warm-starts-1000hz/pid.yaml
# ROS 2 parameter file: --params-file this file, or a scenario's gains_file (absolute path accepted).
/**:
  ros__parameters:
    pid:
      kd: [17.3762, 18.0456, 16.9021, 25.2738, 2.22553, 3.14005, 2.0605]
      ki: [2700.98, 2805.02, 1023.31, 1530.16, 1194.49, 1685.33, 1105.91]
      kp: [1506.64, 1564.67, 1133.1, 1694.34, 200.558, 282.972, 185.686]
