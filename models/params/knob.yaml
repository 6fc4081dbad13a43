# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.017036, -0.00062, -0.0027]
covariance:
- [9.8307e-05, -2.3945e-05, 5.5647e-05]
- [-2.3945e-05, 4.1512e-05, -1.1825e-05]
- [5.5647e-05, -1.1825e-05, 0.000115929]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 21, grasp: 0, fail: 4}
floor: 0.002
rounds: 3
fitted_at: '2026-12-24T18:55:02+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 1121aa15da5e99c97844927afb0b580685b51e8c
  command: handlebt bench paper --split test --replicate 0 --workers 2 --out runs/bench-paper-0
    --json --ship
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper-0/experience-test-0.sqlite
  batches: [knob_cabinet-uniform-test-0, knob_cabinet-success-only-round2-test-0,
    knob_cabinet-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 2c81b2f6076e4a20, handle_refiner.pt: b0fbd7fec04769ac}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
