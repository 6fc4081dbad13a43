# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.007401, -0.002506, 0.002557]
covariance:
- [7.5168e-05, 2.9913e-05, 2.095e-06]
- [2.9913e-05, 0.000122565, 1.2707e-05]
- [2.095e-06, 1.2707e-05, 2.4242e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 23, grasp: 0, fail: 2}
floor: 0.002
rounds: 3
fitted_at: '2026-12-18T13:38:04+00:00'
provenance:
  handlebt: 0.1.0
  commit: 6bed5cc71143a5670e17e059cc5bcc3b89bcf6ae-dirty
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
