# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.00435, 0.01561, 0.002247]
covariance:
- [6.0287e-05, -6.349e-05, -4.8777e-05]
- [-6.349e-05, 0.000415375, 0.000103891]
- [-4.8777e-05, 0.000103891, 0.000123759]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 23, grasp: 1, fail: 1}
floor: 0.002
rounds: 3
fitted_at: '2026-12-25T15:28:50+00:00'
provenance:
  handlebt: 0.3.0.dev0
  commit: 894c52f612fdcc8fc2783f8e0881e865f425225c
  command: handlebt bench paper --split test --replicate 0 --workers 2 --out runs/bench-paper-0
    --json --ship
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper-0/experience-test-0.sqlite
  batches: [lever_door-uniform-test-0, lever_door-success-only-round2-test-0, lever_door-success-only-round3-test-0]
  detector: cnn
  detector_files: {handle_detector.pt: 2c81b2f6076e4a20, handle_refiner.pt: b0fbd7fec04769ac}
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
