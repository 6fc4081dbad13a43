# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: horizontal_bar
frame: handle
mean: [-0.009774, -0.013, -0.002824]
covariance:
- [4.6823e-05, 6.446e-05, -1.875e-06]
- [6.446e-05, 0.001160304, 0.000117261]
- [-1.875e-06, 0.000117261, 2.6078e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 25, grasp: 0, fail: 0}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T06:12:06+00:00'
provenance:
  handlebt: 0.1.0
  commit: 95501196587cb1408fd268e5e98bfa1aa12f5320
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
