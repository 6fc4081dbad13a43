"""Behaviours: the skills, the leaf nodes where trees meet the robot.

One module per skill family: ``.perception`` (detect, select), ``.grasping`` (sample, approach,
grasp, verify, release, retreat), ``.articulation`` (pull), ``.mobility`` (move the base, the arm);
``.motions`` are the non-blocking controllers they run, through the robot's commands and joint
states; ``.handles`` and ``.model_files`` read what the skills pass each other and the model files
trees name. They register with the engine through the ``handlebt.nodes`` entry point and never import
the simulator.
"""

if __name__ != "handlebt.behaviours":  # one name per module: a second name would load a second registry
    raise ImportError(f"import handlebt.behaviours, not {__name__}: handlebt's layers install under handlebt only")
