# yaml-language-server: $schema=handlebt.schema.json
# Open a door held shut by a latch, by its lever. Look, choose the nearest lever (the nearest handle when
# the detector called none a lever: the door has one, and pressing is how it opens), try up to three grasps
# sampled from the learned lever model, press the lever down 45 degrees about its shaft (the latch
# frees at about 25-35), then, still holding it down, swing the door 75 degrees along its hinge arc and
# check it is open at least 60. A failed press or pull backs off and looks again: two rounds in all.
name: open-lever-door
scene: {preset: lever_door}
parameters:
  model: ../models/params/lever.yaml   # learned by `handlebt bench paper`; --set model=null: uniform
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
          - selector:
              name: the nearest lever, else the nearest handle
              children:
                - select_handle: {policy: class, handle_class: lever}
                - select_handle: {policy: nearest}
          - retry:
              name: up to three grasps
              attempts: 3
              child: {include: {file: subtrees/attempt_grasp.yaml, with: {model: "${model}"}}}
          - include: {file: subtrees/press_and_pull.yaml, with: {press: 45.0, angle: 75.0, min_angle: 60.0, control: "${control}"}}
