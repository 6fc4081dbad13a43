# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: vertical_bar
frame: handle
mean: [-0.009365, -0.008849, -0.002519]
covariance:
- [4.8091e-05, -7.1712e-05, -5.329e-06]
- [-7.1712e-05, 0.002371091, 9.1429e-05]
- [-5.329e-06, 9.1429e-05, 9.543e-06]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 24, grasp: 0, fail: 1}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T01:06:42+00:00'
provenance:
  handlebt: 0.1.0
  commit: 8a7d4db3041669399f147f06c0f0c52e7ba562b2
  command: handlebt bench paper --split test --ship --json --out runs/bench-paper
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper/experience-test-0.sqlite
  batches: [fridge-uniform-test-0, fridge-success-only-round2-test-0, fridge-success-only-round3-test-0]
  detector: cnn
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
