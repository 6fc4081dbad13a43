# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.00599, -0.001378, 0.002559]
covariance:
- [7.8305e-05, 1.5751e-05, -8.246e-06]
- [1.5751e-05, 0.000100998, 4.013e-06]
- [-8.246e-06, 4.013e-06, 2.2438e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 1, fail: 2}
floor: 0.002
rounds: 3
fitted_at: '2026-12-18T18:05:44+00:00'
provenance:
  handlebt: 0.1.0
  commit: 6a7d3b97a88f329ac7cc26fa9e1d811e90052f5f-dirty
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
