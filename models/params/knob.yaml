# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.005371, -0.001125, 0.004685]
covariance:
- [9.1143e-05, -3.1658e-05, -1.6724e-05]
- [-3.1658e-05, 5.7491e-05, 4.4375e-05]
- [-1.6724e-05, 4.4375e-05, 0.000158607]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 24, grasp: 0, fail: 1}
floor: 0.002
rounds: 3
fitted_at: '2026-12-25T08:17:46+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 58e7b642d8c54c421a421127e5c968f35d78f66a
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
