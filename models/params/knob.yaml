# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.003142, 0.006161, 0.005063]
covariance:
- [1.9621e-05, -1.9233e-05, 1.2655e-05]
- [-1.9233e-05, 7.4774e-05, -3.1234e-05]
- [1.2655e-05, -3.1234e-05, 2.412e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 17, grasp: 3, fail: 5}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T01:10:57+00:00'
provenance:
  handlebt: 0.1.0
  commit: 8a7d4db3041669399f147f06c0f0c52e7ba562b2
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
