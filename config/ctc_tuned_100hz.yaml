# Gains tuned by `baxter-dac tune` (ctc at 100 Hz): best feasible trial 1033
# of study 'ctc-100hz-seed1' (1200 trials in the study). Objective (worst max|e| after 1.5 s + penalties over the
# training set tune_train_wide_2kg, tune_train_sweep_1kg_noise, tune_train_compact_friction_2x, tune_train_wide_noise): 0.3360 deg. Command:
#   baxter-dac tune --controller ctc --rate 100 --trials 1200 --patience 300 --seed 1 --jobs 1 --out runs/tune-shipped/ctc-100hz-seed1 --study ctc-100hz-seed1 --no-progress --no-figures --warm-start runs/tune-shipped/warm-starts-100hz/ctc.yaml
# ROS 2 parameter file: --params-file this file, or a scenario's gains_file (absolute path accepted).
/**:
  ros__parameters:
    ctc:
      kd: [39.5848, 39.5848, 53.3574, 53.3574, 131.377, 131.377, 131.377]
      ki: [18298.3, 18298.3, 628.722, 628.722, 55449.3, 55449.3, 55449.3]
      kp: [877.106, 877.106, 6038.8, 6038.8, 7638.49, 7638.49, 7638.49]
