# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.008044, 0.019711, -0.000438]
covariance:
- [1.8521e-05, -3.1308e-05, -2.382e-06]
- [-3.1308e-05, 0.000459738, -6.222e-05]
- [-2.382e-06, -6.222e-05, 8.87e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 21
outcomes: {grasp+pull: 14, grasp: 1, fail: 6}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T01:14:27+00:00'
provenance:
  handlebt: 0.1.0
  commit: 8a7d4db3041669399f147f06c0f0c52e7ba562b2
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
