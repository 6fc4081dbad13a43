# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.006755, 0.003696, 0.00451]
covariance:
- [5.078e-05, -1.6369e-05, -1.4797e-05]
- [-1.6369e-05, 0.000131258, -1.3098e-05]
- [-1.4797e-05, -1.3098e-05, 2.9249e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 1, fail: 2}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T03:25:05+00:00'
provenance:
  handlebt: 0.1.0
  commit: 69889343a513ec8e751505e455fe15e5c703fa62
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
