# yaml-language-server: $schema=handlebt.schema.json
# Open the drawer in front of the robot. Look with the head camera, choose the nearest handle, then
# try up to three grasps, each sampled from the learned grasp model (with a recovery that opens the
# hand and backs off), pull the drawer 30 cm and check it is open at least 25 cm. A failed pull backs
# off and looks again, since the handle may have moved: two rounds in all.
name: open-drawer
scene: {preset: drawer}
parameters:
  model: ../models/params/horizontal_bar.yaml   # learned by `handlebt bench paper`; --set model=null: uniform
  control: compliant   # how the pull carries the hand; --set control=stiff: the baseline
root:
  retry:
    name: look again after a failed pull
    attempts: 2
    child:
      sequence:
        name: open the drawer
        children:
          - include: subtrees/look.yaml
          - select_handle: {policy: nearest}
          - retry:
              name: up to three grasps
              attempts: 3
              child: {include: {file: subtrees/attempt_grasp.yaml, with: {model: "${model}"}}}
          - include: {file: subtrees/pull_open.yaml, with: {distance: 0.30, min_distance: 0.25, control: "${control}"}}
