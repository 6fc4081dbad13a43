# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: horizontal_bar
frame: handle
mean: [-0.013025, -0.007162, -0.002885]
covariance:
- [4.8196e-05, 5.4154e-05, 4.643e-06]
- [5.4154e-05, 0.001371784, 3.3537e-05]
- [4.643e-06, 3.3537e-05, 1.5344e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 24, grasp: 0, fail: 1}
floor: 0.002
rounds: 3
fitted_at: '2026-12-18T20:14:17+00:00'
provenance:
  handlebt: 0.1.0
  commit: 2a4bd3c740dc6174591e771b0f1deee634d7a5c5
  command: handlebt bench paper --split test --ship --json
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper/experience-test-0.sqlite
  batches: [drawer-uniform-test-0, drawer-success-only-round2-test-0, drawer-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 4f5508685fc3564b, handle_refiner.pt: 346729622f781657}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
