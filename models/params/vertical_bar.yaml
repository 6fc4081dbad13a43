# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: vertical_bar
frame: handle
mean: [-0.012362, -0.005563, -0.000895]
covariance:
- [5.0049e-05, 7.0882e-05, 3.606e-06]
- [7.0882e-05, 0.00149998, 5.4087e-05]
- [3.606e-06, 5.4087e-05, 9.818e-06]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 21, grasp: 0, fail: 4}
floor: 0.002
rounds: 3
fitted_at: '2026-12-18T20:16:46+00:00'
provenance:
  handlebt: 0.1.0
  commit: 2a4bd3c740dc6174591e771b0f1deee634d7a5c5
  command: handlebt bench paper --split test --ship --json
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper/experience-test-0.sqlite
  batches: [fridge-uniform-test-0, fridge-success-only-round2-test-0, fridge-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 4f5508685fc3564b, handle_refiner.pt: 346729622f781657}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
