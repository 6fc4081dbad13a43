# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.01529, -0.001908, -0.003063]
covariance:
- [0.000114805, -3.1846e-05, 4.0351e-05]
- [-3.1846e-05, 3.9654e-05, -1.137e-06]
- [4.0351e-05, -1.137e-06, 9.766e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 21, grasp: 0, fail: 4}
floor: 0.002
rounds: 3
fitted_at: '2026-12-25T00:09:52+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 06623793a562a69d04da1207a6e9068239279bfb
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
