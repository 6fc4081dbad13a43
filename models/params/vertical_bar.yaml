# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: vertical_bar
frame: handle
mean: [-0.00999, -0.032153, 4.5e-05]
covariance:
- [4.9332e-05, -1.3819e-05, -1.1647e-05]
- [-1.3819e-05, 0.002400365, 0.00013731]
- [-1.1647e-05, 0.00013731, 2.3162e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 24, grasp: 1, fail: 0}
floor: 0.002
rounds: 3
fitted_at: '2026-12-13T20:11:15+00:00'
