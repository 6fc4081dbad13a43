# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.012584, 0.0069, -0.001371]
covariance:
- [3.1335e-05, -4.86e-06, 3.34e-07]
- [-4.86e-06, 0.00047193, 9.847e-06]
- [3.34e-07, 9.847e-06, 3.522e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 20, grasp: 3, fail: 2}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T06:19:50+00:00'
provenance:
  handlebt: 0.1.0
  commit: 95501196587cb1408fd268e5e98bfa1aa12f5320
  command: handlebt bench paper --split test --ship --json --out runs/bench-paper
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper/experience-test-0.sqlite
  batches: [lever_door-uniform-test-0, lever_door-success-only-round2-test-0, lever_door-success-only-round3-test-0]
  detector: cnn
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
