# yaml-language-server: $schema=handlebt.schema.json
# Open the fridge door in front of the robot. Look, choose the nearest handle (the vertical bar near
# the door's free edge), try up to three grasps sampled from the learned grasp model, then swing the door 75
# degrees along its hinge arc, the base following, and check it is open at least 60 degrees. A failed
# pull backs off and looks again: two rounds in all.
name: open-fridge
scene: {preset: fridge}
parameters:
  model: ../models/params/vertical_bar.yaml   # learned by `handlebt bench paper`; --set model=null: uniform
  control: compliant   # how the pull carries the hand; --set control=stiff: the baseline
root:
  retry:
    name: look again after a failed pull
    attempts: 2
    child:
      sequence:
        name: open the door
        children:
          - include: subtrees/look.yaml
          - select_handle: {policy: nearest}
          - retry:
              name: up to three grasps
              attempts: 3
              child: {include: {file: subtrees/attempt_grasp.yaml, with: {model: "${model}"}}}
          - include: {file: subtrees/pull_open.yaml, with: {angle: 75.0, min_angle: 60.0, control: "${control}"}}
