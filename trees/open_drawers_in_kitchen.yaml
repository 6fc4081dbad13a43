# yaml-language-server: $schema=handlebt.schema.json
# Open every drawer of a kitchen's counter from wherever the robot starts: turn and look until a drawer's bar
# (a horizontal bar) is seen, mapping the floor as it looks, and drive round everything mapped to stand in
# front of it; then, as open_all_drawers does, look once and open each bar seen (up to three grasps each),
# top to bottom, letting go and backing off after each. Knobs, levers and bars out of reach are passed over.
# It succeeds when every bar within reach was opened.
name: open-drawers-in-kitchen
scene: {preset: kitchen}
parameters:
  model: ../models/params/horizontal_bar.yaml   # the learned drawer-handle model (null: uniform)
  control: compliant   # how the pull carries the hand; --set control=stiff: the baseline
root:
  sequence:
    name: find the counter and open every drawer
    children:
      - include: {file: subtrees/find_and_go.yaml, with: {handle_class: horizontal_bar}}
      - include: subtrees/look.yaml
      - for_each:
          name: each handle seen
          items: "{detections}"
          item: handle
          on_failure: continue
          succeed_if: all
          child:
            selector:
              name: pass over, or open
              children:
                - inverter:
                    name: not a drawer's bar
                    child: {condition: {key: handle.class, op: ==, value: horizontal_bar}}
                - sequence:
                    name: open this drawer
                    children:
                      - retry:
                          name: up to three grasps
                          attempts: 3
                          child: {include: {file: subtrees/attempt_grasp.yaml, with: {model: "${model}"}}}
                      - include: {file: subtrees/pull_open.yaml, with: {control: "${control}"}}
                      - release: {}
                      - retreat: {distance: 0.10}
                - condition:
                    name: out of reach, passed over
                    key: failure.reason
                    value: unreachable
