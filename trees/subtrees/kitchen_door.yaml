# yaml-language-server: $schema=../handlebt.schema.json
# Find the tall cupboard door of a kitchen and open it (its lever pressed to draw the latch, then pulled open): turn and look until a lever is
# seen and reached (find_and_go.yaml), then look again from there, grasp it (up to three attempts) and open
# it. A failed opening backs off and looks again: two rounds in all. open_in_kitchen.yaml includes it as
# `--set target=door`.
name: kitchen-door
parameters:
  model: ../models/params/lever.yaml   # the learned grasp model of a lever (relative to the top-level tree; null: uniform)
  control: compliant   # how the pull carries the hand (stiff: the baseline)
root:
  sequence:
    name: find the tall cupboard door and open it
    children:
      - include: {file: find_and_go.yaml, with: {handle_class: lever}}
      - retry:
          name: look again after a failed opening
          attempts: 2
          child:
            sequence:
              name: open it
              children:
                - include: look.yaml
                - select_handle: {policy: class, handle_class: lever}
                - retry:
                    name: up to three grasps
                    attempts: 3
                    child: {include: {file: attempt_grasp.yaml, with: {model: "${model}"}}}
                - {include: {file: press_and_pull.yaml, with: {press: 45.0, angle: 75.0, min_angle: 60.0, control: "${control}"}}}
