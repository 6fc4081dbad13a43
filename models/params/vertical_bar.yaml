# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: vertical_bar
frame: handle
mean: [-0.006425, -0.016164, 0.001905]
covariance:
- [5.6406e-05, -5.1341e-05, 9.67e-07]
- [-5.1341e-05, 0.001656652, -2.002e-05]
- [9.67e-07, -2.002e-05, 1.8334e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 23
outcomes: {grasp+pull: 22, grasp: 0, fail: 1}
floor: 0.002
rounds: 3
fitted_at: '2026-12-14T22:49:30+00:00'
provenance:
  handlebt: 0.1.0
  commit: 6b4e1ddd420754cab1b8b121c57d554b5df6664f
  command: handlebt bench paper --split test --out test --ship --json
  replicate: 0
  training_seeds: [0, 99]
  store: test/experience-test-0.sqlite
  batches: [fridge-uniform-test-0, fridge-success-only-round2-test-0, fridge-success-only-round3-test-0]
  detector: cnn
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
