# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.012103, 0.000416, -0.000793]
covariance:
- [6.2515e-05, -1.9539e-05, 6.517e-06]
- [-1.9539e-05, 0.000457617, 0.000129714]
- [6.517e-06, 0.000129714, 9.4077e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 2, fail: 1}
floor: 0.002
rounds: 3
fitted_at: '2026-12-24T19:02:42+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 1121aa15da5e99c97844927afb0b580685b51e8c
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
