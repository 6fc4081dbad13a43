"""Behaviours: the skills, the leaf nodes where trees meet the robot.

One module per skill family: :mod:`.perception` (detect, select), :mod:`.grasping` (sample, approach,
grasp, verify, release, retreat), :mod:`.articulation` (pull), :mod:`.mobility` (move the base, the arm);
:mod:`.motions` are the non-blocking controllers they run, through the robot's commands and joint
states; :mod:`.handles` and :mod:`.model_files` read what the skills pass each other and the model files
trees name. They register with the engine through the ``handlebt.nodes`` entry point and never import
the simulator.
"""

if __name__ != "handlebt.behaviours":  # one name per module: a second name would load a second registry
    raise ImportError(f"import handlebt.behaviours, not {__name__}: handlebt's layers install under handlebt only")
