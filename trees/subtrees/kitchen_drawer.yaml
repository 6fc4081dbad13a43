# yaml-language-server: $schema=../handlebt.schema.json
# Find a drawer of the counter of a kitchen and open it (its bar, pulled straight out): turn and look until a horizontal bar is
# seen and reached (find_and_go.yaml), then look again from there, grasp it (up to three attempts) and open
# it. A failed opening backs off and looks again: two rounds in all. open_in_kitchen.yaml includes it as
# `--set target=drawer`.
name: kitchen-drawer
parameters:
  model: ../models/params/horizontal_bar.yaml   # the learned grasp model of a horizontal bar (relative to the top-level tree; null: uniform)
  control: compliant   # how the pull carries the hand (stiff: the baseline)
root:
  sequence:
    name: find a drawer of the counter and open it
    children:
      - include: {file: find_and_go.yaml, with: {handle_class: horizontal_bar}}
      - retry:
          name: look again after a failed opening
          attempts: 2
          child:
            sequence:
              name: open it
              children:
                - include: look.yaml
                - select_handle: {policy: class, handle_class: horizontal_bar}
                - retry:
                    name: up to three grasps
                    attempts: 3
                    child: {include: {file: attempt_grasp.yaml, with: {model: "${model}"}}}
                - {include: {file: pull_open.yaml, with: {control: "${control}"}}}
