# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.012752, 0.007534, -0.001584]
covariance:
- [3.2509e-05, -3.038e-06, -3.01e-07]
- [-3.038e-06, 0.000497573, 1.3088e-05]
- [-3.01e-07, 1.3088e-05, 3.6326e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 19, grasp: 4, fail: 2}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T08:12:43+00:00'
provenance:
  handlebt: 0.1.0
  commit: 2736d1fd2f92391f0eb061279ffc4e9807de18c6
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
