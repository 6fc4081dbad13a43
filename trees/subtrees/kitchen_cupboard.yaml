# yaml-language-server: $schema=../handlebt.schema.json
# Find the cupboard of a kitchen and open it (its knob, pulled along its hinge's arc 75 degrees (open when at least 60)): turn and look until a knob is
# seen and reached (find_and_go.yaml), then look again from there, grasp it (up to three attempts) and open
# it. A failed opening backs off and looks again: two rounds in all. open_in_kitchen.yaml includes it as
# `--set target=cupboard`.
name: kitchen-cupboard
parameters:
  model: ../models/params/knob.yaml   # the learned grasp model of a knob (relative to the top-level tree; null: uniform)
  control: compliant   # how the pull carries the hand (stiff: the baseline)
root:
  sequence:
    name: find the cupboard and open it
    children:
      - include: {file: find_and_go.yaml, with: {handle_class: knob}}
      - retry:
          name: look again after a failed opening
          attempts: 2
          child:
            sequence:
              name: open it
              children:
                - include: look.yaml
                - select_handle: {policy: class, handle_class: knob}
                - retry:
                    name: up to three grasps
                    attempts: 3
                    child: {include: {file: attempt_grasp.yaml, with: {model: "${model}"}}}
                - {include: {file: pull_open.yaml, with: {angle: 75.0, min_angle: 60.0, control: "${control}"}}}
