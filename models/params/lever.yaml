# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.012141, 0.004298, -0.002784]
covariance:
- [2.5549e-05, -5.3321e-05, -2.054e-06]
- [-5.3321e-05, 0.00072365, 1.6384e-05]
- [-2.054e-06, 1.6384e-05, 2.2566e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 21, grasp: 1, fail: 3}
floor: 0.002
rounds: 3
fitted_at: '2026-12-17T22:50:25+00:00'
provenance:
  handlebt: 0.1.0
  commit: c079a40a4dcc45bcb711edc592908788735daae0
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
