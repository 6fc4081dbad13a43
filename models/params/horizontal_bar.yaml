# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: horizontal_bar
frame: handle
mean: [-0.01312, 0.013208, -0.000738]
covariance:
- [7.7622e-05, -1.4031e-05, 2.33e-06]
- [-1.4031e-05, 0.000933882, 6.998e-05]
- [2.33e-06, 6.998e-05, 1.586e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 24, grasp: 0, fail: 1}
floor: 0.002
rounds: 3
fitted_at: '2026-12-14T22:44:26+00:00'
provenance:
  handlebt: 0.1.0
  commit: 6b4e1ddd420754cab1b8b121c57d554b5df6664f
  command: handlebt bench paper --split test --out test --ship --json
  replicate: 0
  training_seeds: [0, 99]
  store: test/experience-test-0.sqlite
  batches: [drawer-uniform-test-0, drawer-success-only-round2-test-0, drawer-success-only-round3-test-0]
  detector: cnn
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
