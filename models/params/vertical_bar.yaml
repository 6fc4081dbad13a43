# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: vertical_bar
frame: handle
mean: [-0.01246, -0.008813, -0.001268]
covariance:
- [5.0925e-05, 9.9231e-05, 6.386e-06]
- [9.9231e-05, 0.002059187, 0.000108985]
- [6.386e-06, 0.000108985, 1.4879e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 0, fail: 3}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T03:22:11+00:00'
provenance:
  handlebt: 0.1.0
  commit: 69889343a513ec8e751505e455fe15e5c703fa62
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
