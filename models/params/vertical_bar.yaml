# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: vertical_bar
frame: handle
mean: [-0.011464, 0.013514, 2.9e-05]
covariance:
- [5.3048e-05, 3.5879e-05, -1.7733e-05]
- [3.5879e-05, 0.002701568, -6.2528e-05]
- [-1.7733e-05, -6.2528e-05, 6.6265e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 14, grasp: 2, fail: 9}
floor: 0.002
rounds: 3
fitted_at: '2026-12-25T00:01:06+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 06623793a562a69d04da1207a6e9068239279bfb
  command: handlebt bench paper --split test --replicate 0 --workers 2 --out runs/bench-paper-0
    --json --ship
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper-0/experience-test-0.sqlite
  batches: [fridge-uniform-test-0, fridge-success-only-round2-test-0, fridge-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 2c81b2f6076e4a20, handle_refiner.pt: b0fbd7fec04769ac}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
