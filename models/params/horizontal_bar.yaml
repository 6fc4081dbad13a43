# A W-MLE grasp model: a Gaussian over grasp positions in the handle frame (m), written by handlebt.
format: handlebt.grasp_model/1
handle_class: horizontal_bar
frame: handle
mean: [-0.006556, -0.016665, -0.002883]
covariance:
- [5.9174e-05, -1.183e-05, -6.098e-06]
- [-1.183e-05, 0.00126322, -2.8064e-05]
- [-6.098e-06, -2.8064e-05, 1.7955e-05]
weights: {grasp+pull: 1.0, grasp: 0.0, fail: 0.0}
samples: 25
outcomes: {grasp+pull: 22, grasp: 0, fail: 3}
floor: 0.002
rounds: 3
fitted_at: '2026-12-13T20:09:16+00:00'
