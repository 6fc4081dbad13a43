# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.010317, -0.002022, -0.000898]
covariance:
- [6.4139e-05, -7.1791e-05, 1.994e-06]
- [-7.1791e-05, 0.000466578, 5.0178e-05]
- [1.994e-06, 5.0178e-05, 0.000100316]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 23, grasp: 1, fail: 1}
floor: 0.002
rounds: 3
fitted_at: '2026-12-25T00:24:23+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 06623793a562a69d04da1207a6e9068239279bfb
  command: handlebt bench paper --split test --replicate 0 --workers 2 --out runs/bench-paper-0
    --json --ship
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper-0/experience-test-0.sqlite
  batches: [lever_door-uniform-test-0, lever_door-success-only-round2-test-0, lever_door-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 2c81b2f6076e4a20, handle_refiner.pt: b0fbd7fec04769ac}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
