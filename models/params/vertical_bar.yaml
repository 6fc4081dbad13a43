# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: vertical_bar
frame: handle
mean: [-0.011878, -0.007726, 3.6e-05]
covariance:
- [2.0453e-05, 0.000170797, 2.041e-06]
- [0.000170797, 0.004731254, 0.0001529]
- [2.041e-06, 0.0001529, 1.6605e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 16, grasp: 5, fail: 4}
floor: 0.002
rounds: 3
fitted_at: '2026-12-22T07:19:39+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 7e82cc6fe8a0c22edf7fe2bea925949b417403de-dirty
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
