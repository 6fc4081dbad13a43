# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: horizontal_bar
frame: handle
mean: [-0.00879, -0.016734, -0.001087]
covariance:
- [8.3865e-05, -7.2258e-05, 6.05e-06]
- [-7.2258e-05, 0.001033717, -7.3834e-05]
- [6.05e-06, -7.3834e-05, 1.4262e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 20, grasp: 1, fail: 4}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T01:03:31+00:00'
provenance:
  handlebt: 0.1.0
  commit: 8a7d4db3041669399f147f06c0f0c52e7ba562b2
  command: handlebt bench paper --split test --ship --json --out runs/bench-paper
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper/experience-test-0.sqlite
  batches: [drawer-uniform-test-0, drawer-success-only-round2-test-0, drawer-success-only-round3-test-0]
  detector: cnn
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
