"""Learned and estimated models, and the task's vocabulary: no PyBullet, no behaviour trees.

``.task`` (a grasp attempt, its outcome levels, what counts as opened), ``.grasp_model`` (the
W-MLE Gaussian), ``.experience`` (the store of rollouts), ``.detector``, ``.refiner`` and
``.detection_metrics`` (the CNN handle detector, trained in torch; ``.onnx_inference`` runs it on
ONNX Runtime), ``.geometry`` (handle boxes from depth).
"""

if __name__ != "handlebt.models":  # one name per module: a second name would load a second registry
    raise ImportError(f"import handlebt.models, not {__name__}: handlebt's layers install under handlebt only")
