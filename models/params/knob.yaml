# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.005181, -0.003846, 0.000692]
covariance:
- [4.5624e-05, 2.3227e-05, -1.159e-05]
- [2.3227e-05, 0.000130269, -4.067e-06]
- [-1.159e-05, -4.067e-06, 3.3396e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 21, grasp: 1, fail: 3}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T08:09:45+00:00'
provenance:
  handlebt: 0.1.0
  commit: 2736d1fd2f92391f0eb061279ffc4e9807de18c6
  command: handlebt bench paper --split test --ship --json --out runs/bench-paper
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper/experience-test-0.sqlite
  batches: [knob_cabinet-uniform-test-0, knob_cabinet-success-only-round2-test-0,
    knob_cabinet-success-only-round3-test-0]
  detector: cnn
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
