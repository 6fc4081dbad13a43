# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: vertical_bar
frame: handle
mean: [-0.01246, -0.008885, -0.001271]
covariance:
- [5.0872e-05, 9.8913e-05, 6.379e-06]
- [9.8913e-05, 0.002060826, 0.000108954]
- [6.379e-06, 0.000108954, 1.4888e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 0, fail: 3}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T06:14:26+00:00'
provenance:
  handlebt: 0.1.0
  commit: 95501196587cb1408fd268e5e98bfa1aa12f5320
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
