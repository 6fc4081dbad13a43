# yaml-language-server: $schema=../handlebt.schema.json
# Open one drawer of a cabinet with several handles in view (three drawers, a knob and a lever that
# open nothing). Which one is the policy's choice, stated in the tree rather than left to chance:
# by default the nearest fixed bar. Pass other parameters when including this tree, e.g.
# `include: {file: open_any.yaml, with: {policy: index, index: 2}}` for the third from the top.
name: open-any
scene: {preset: cabinet, drawers: 3, decoys: 2}
parameters:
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
          - detect_handle: {detector: oracle}
          - select_handle: {policy: "${policy}", handle_class: "${handle_class}", index: "${index}"}
          - retry:
              name: up to three grasps
              attempts: 3
              child: {include: subtrees/attempt_grasp.yaml}
          - include: {file: subtrees/pull_open.yaml, with: {distance: 0.30, min_distance: 0.25}}
