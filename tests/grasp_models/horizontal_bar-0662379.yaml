# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: horizontal_bar
frame: handle
mean: [-0.009449, 0.00358, 0.002727]
covariance:
- [4.846e-05, 8.6071e-05, 3.034e-06]
- [8.6071e-05, 0.004956453, 6.7384e-05]
- [3.034e-06, 6.7384e-05, 5.189e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 17, grasp: 4, fail: 4}
floor: 0.002
rounds: 3
fitted_at: '2026-12-24T23:46:51+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 06623793a562a69d04da1207a6e9068239279bfb
  command: handlebt bench paper --split test --replicate 0 --workers 2 --out runs/bench-paper-0
    --json --ship
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper-0/experience-test-0.sqlite
  batches: [drawer-uniform-test-0, drawer-success-only-round2-test-0, drawer-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 2c81b2f6076e4a20, handle_refiner.pt: b0fbd7fec04769ac}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
