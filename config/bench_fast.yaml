# The same pick-and-place 1.4 times faster (trajectory.time_scale 1.4: at 1.5 S1 would need 1.598 rad/s, above its 1.5 rad/s limit).
# Benchmark scenario (baxter-dac bench): every controller of the matrix runs on it; the
# controller.type below is only the default for `baxter-dac simulate`. Layered on top of
# gains_file (dac_table2.yaml); everything not set here has the default of
# baxter_dac/params.py (the paper scenario: 100 Hz control, 1 kHz physics, ZOH, gravity
# compensated, Coulomb friction c1 = [1.0, 1.0, 0.8, 0.8, 0.3, 0.3, 0.2] N·m).
/**:
  ros__parameters:
    scenario:
      name: bench_fast
      description: "pick-and-place 1.4x faster"
    gains_file: dac_table2.yaml
    controller:
      type: dac
    seed: 0
    trajectory:
      time_scale: 1.4
