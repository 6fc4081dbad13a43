# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.013364, 0.008113, -0.003395]
covariance:
- [2.092e-05, 6.37e-07, -1.327e-06]
- [6.37e-07, 0.000457582, 1.6389e-05]
- [-1.327e-06, 1.6389e-05, 2.4336e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 19, grasp: 4, fail: 2}
floor: 0.002
rounds: 3
fitted_at: '2026-12-17T20:07:27+00:00'
provenance:
  handlebt: 0.1.0
  commit: 26c560a9bc67eb26a2043f58d9a2255aad94e440
  command: handlebt bench paper --split test --ship --json
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper/experience-test-0.sqlite
  batches: [lever_door-uniform-test-0, lever_door-success-only-round2-test-0, lever_door-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 5167dd1466d3c0ea, handle_refiner.pt: 1dfd8a2d3ecb65f7}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
