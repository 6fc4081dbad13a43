# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.008233, -0.002451, 0.002893]
covariance:
- [7.27e-05, 1.4728e-05, -8.033e-06]
- [1.4728e-05, 0.000109362, 4.376e-06]
- [-8.033e-06, 4.376e-06, 2.5096e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 1, fail: 2}
floor: 0.002
rounds: 3
fitted_at: '2026-12-17T20:01:42+00:00'
provenance:
  handlebt: 0.1.0
  commit: 26c560a9bc67eb26a2043f58d9a2255aad94e440
  command: handlebt bench paper --split test --ship --json
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper/experience-test-0.sqlite
  batches: [knob_cabinet-uniform-test-0, knob_cabinet-success-only-round2-test-0,
    knob_cabinet-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 5167dd1466d3c0ea, handle_refiner.pt: 1dfd8a2d3ecb65f7}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
