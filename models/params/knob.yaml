# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.005035, -0.003187, 0.00116]
covariance:
- [6.5387e-05, 3.4791e-05, -1.8812e-05]
- [3.4791e-05, 0.000132059, 5.046e-06]
- [-1.8812e-05, 5.046e-06, 3.2874e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 0, fail: 3}
floor: 0.002
rounds: 3
fitted_at: '2026-12-18T20:18:53+00:00'
provenance:
  handlebt: 0.1.0
  commit: 2a4bd3c740dc6174591e771b0f1deee634d7a5c5
  command: handlebt bench paper --split test --ship --json
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper/experience-test-0.sqlite
  batches: [knob_cabinet-uniform-test-0, knob_cabinet-success-only-round2-test-0,
    knob_cabinet-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 4f5508685fc3564b, handle_refiner.pt: 346729622f781657}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
