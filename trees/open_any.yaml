# yaml-language-server: $schema=../handlebt.schema.json
# Open one drawer of a cabinet with several handles in view (three drawers, a knob and a lever that
# open nothing). Which one is the policy's choice, stated in the tree rather than left to chance:
# by default the nearest fixed bar. Choose another with --set: detections are ordered top to bottom,
# then left to right (drawer0, drawer1, knob, lever, drawer2), so
# `handlebt run trees/open_any.yaml --set policy=index --set index=4` opens the bottom drawer.
name: open-any
scene: {preset: cabinet, drawers: 3, decoys: 2}
parameters:
  model: ../models/params/horizontal_bar.yaml   # learned by `handlebt bench paper`; --set model=null: uniform
  policy: class               # nearest | largest | highest_score | class | index
  handle_class: horizontal_bar
  index: 0
root:
  retry:
    name: look again after a failed pull
    attempts: 2
    child:
      sequence:
        name: open the chosen drawer
        children:
          - include: subtrees/look.yaml
          - select_handle: {policy: "${policy}", handle_class: "${handle_class}", index: "${index}"}
          - retry:
              name: up to three grasps
              attempts: 3
              child: {include: {file: subtrees/attempt_grasp.yaml, with: {model: "${model}"}}}
          - include: {file: subtrees/pull_open.yaml, with: {distance: 0.30, min_distance: 0.25}}
