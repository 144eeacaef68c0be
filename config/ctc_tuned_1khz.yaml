# Gains tuned by `baxter-dac tune` (ctc at 1000 Hz): best feasible trial 449
# of study 'ctc-1000hz-seed1' (850 trials in the study). Objective (worst max|e| after 1.5 s + penalties over the
# training set tune_train_1khz_wide_2kg_noise, tune_train_1khz_sweep_friction_2x): 0.2538 deg. Command:
#   baxter-dac tune --controller ctc --rate 1000 --trials 1200 --patience 400 --seed 1 --jobs 1 --out runs/tune-shipped/ctc-1000hz-seed1 --study ctc-1000hz-seed1 --no-progress --no-figures --warm-start runs/tune-shipped/warm-starts-1000hz/ctc.yaml
# ROS 2 parameter file: --params-file this file, or a scenario's gains_file (absolute path accepted).
/**:
  ros__parameters:
    ctc:
      kd: [60.7534, 60.7534, 63.8089, 63.8089, 88.7005, 88.7005, 88.7005]
      ki: [26280.9, 26280.9, 2334.82, 2334.82, 207451.0, 207451.0, 207451.0]
      kp: [4565.71, 4565.71, 11160.5, 11160.5, 15625.0, 15625.0, 15625.0]
