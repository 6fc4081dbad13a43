"""Learning programs: collecting rollouts into the experience store, fitting grasp models, training the detector.

``.collect`` runs episodes (a process pool or Ray) and stores each, ``.training`` fits the W-MLE
grasp model from the store (once or in rounds), ``.detector_training`` trains and evaluates the CNN
handle detector on rendered frames. The models themselves live in ``models/``.
"""
