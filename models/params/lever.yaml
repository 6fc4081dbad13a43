# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.003585, 0.006204, 4.3e-05]
covariance:
- [5.8981e-05, -1.442e-06, -2.1036e-05]
- [-1.442e-06, 0.000546966, 8.1793e-05]
- [-2.1036e-05, 8.1793e-05, 7.7781e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 3, fail: 0}
floor: 0.002
rounds: 3
fitted_at: '2026-12-25T08:24:31+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 58e7b642d8c54c421a421127e5c968f35d78f66a
  command: handlebt bench paper --split test --replicate 0 --workers 2 --out runs/bench-paper-0
    --json --ship
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper-0/experience-test-0.sqlite
  batches: [lever_door-uniform-test-0, lever_door-success-only-round2-test-0, lever_door-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 2c81b2f6076e4a20, handle_refiner.pt: b0fbd7fec04769ac}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
