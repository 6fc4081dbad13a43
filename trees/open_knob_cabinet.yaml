# yaml-language-server: $schema=handlebt.schema.json
# Open a cabinet door by its round knob. Look, choose the nearest knob, try up to three grasps sampled
# from the learned knob model (the grasp check asks both fingers to stop on the knob: one finger past
# the sphere's curve only hooks it), then swing the door 75 degrees along its hinge arc, the base
# following, and check it is open at least 60. A failed pull backs off and looks again: two rounds.
name: open-knob-cabinet
scene: {preset: knob_cabinet}
parameters:
  model: ../models/params/knob.yaml   # learned by `handlebt bench paper`; --set model=null: uniform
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
          - select_handle: {policy: class, handle_class: knob}
          - retry:
              name: up to three grasps
              attempts: 3
              child: {include: {file: subtrees/attempt_grasp.yaml, with: {model: "${model}"}}}
          - include: {file: subtrees/pull_open.yaml, with: {angle: 75.0, min_angle: 60.0, control: "${control}"}}
