# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: horizontal_bar
frame: handle
mean: [-0.011513, 0.006034, -0.003077]
covariance:
- [1.984e-05, 3.2238e-05, -1.793e-06]
- [3.2238e-05, 0.000962011, -8.973e-06]
- [-1.793e-06, -8.973e-06, 1.1091e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 23, grasp: 1, fail: 1}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T03:20:02+00:00'
provenance:
  handlebt: 0.1.0
  commit: 69889343a513ec8e751505e455fe15e5c703fa62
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
