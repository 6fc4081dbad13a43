# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.01496, -0.001301, 0.00138]
covariance:
- [1.2763e-05, 1.0152e-05, -1.5551e-05]
- [1.0152e-05, 1.5762e-05, -1.8016e-05]
- [-1.5551e-05, -1.8016e-05, 3.1598e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 19, grasp: 2, fail: 4}
floor: 0.002
rounds: 3
fitted_at: '2026-12-22T07:24:14+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 7e82cc6fe8a0c22edf7fe2bea925949b417403de-dirty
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
