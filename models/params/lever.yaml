# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.014017, 0.016669, -0.002201]
covariance:
- [1.9765e-05, 4.652e-06, -2.027e-06]
- [4.652e-06, 0.000304056, 4.6429e-05]
- [-2.027e-06, 4.6429e-05, 3.9452e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 21
outcomes: {grasp+pull: 16, grasp: 3, fail: 2}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T03:27:31+00:00'
provenance:
  handlebt: 0.1.0
  commit: 69889343a513ec8e751505e455fe15e5c703fa62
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
