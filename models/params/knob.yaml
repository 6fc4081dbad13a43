# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: knob
frame: handle
mean: [-0.005446, -0.002706, 0.001759]
covariance:
- [5.7782e-05, 2.0902e-05, -2.2213e-05]
- [2.0902e-05, 0.000116087, -1.382e-06]
- [-2.2213e-05, -1.382e-06, 3.1483e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 2, fail: 1}
floor: 0.002
rounds: 3
fitted_at: '2026-12-15T06:16:48+00:00'
provenance:
  handlebt: 0.1.0
  commit: 95501196587cb1408fd268e5e98bfa1aa12f5320
  command: handlebt bench paper --split test --ship --json --out runs/bench-paper
  replicate: 0
  training_seeds: [0, 99]
  store: runs/bench-paper/experience-test-0.sqlite
  batches: [knob_cabinet-uniform-test-0, knob_cabinet-success-only-round2-test-0,
    knob_cabinet-success-only-round3-test-0]
  detector: cnn
  rollouts: 100
  rounds: 3
  weighting: success_only
  method: success-only
