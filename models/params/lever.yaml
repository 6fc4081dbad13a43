# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.012065, 0.003548, -0.002435]
covariance:
- [2.4506e-05, -5.207e-05, -1.416e-06]
- [-5.207e-05, 0.000702567, 1.0129e-05]
- [-1.416e-06, 1.0129e-05, 2.4091e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 0, fail: 3}
floor: 0.002
rounds: 3
fitted_at: '2026-12-18T01:13:57+00:00'
provenance:
  handlebt: 0.1.0
  commit: 1200b8081bcc3d4b96baae21aa7bfca161cf0c6e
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
