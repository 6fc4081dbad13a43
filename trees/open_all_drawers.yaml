# yaml-language-server: $schema=handlebt.schema.json
# Open every drawer of the cabinet: look once, then for each handle seen that is a horizontal bar,
# grasp it (up to three attempts), pull it open, let go and back off. Knobs and levers are passed over,
# and so is a "handle" the arm cannot reach (the detector's weak finds low on the carcass are such).
# It succeeds when every bar within reach was opened.
name: open-all-drawers
scene: {preset: cabinet}
parameters:
  model: ../models/params/horizontal_bar.yaml   # the learned drawer-handle model (null: uniform)
  control: compliant   # how the pull carries the hand; --set control=stiff: the baseline
root:
  sequence:
    name: open every drawer
    children:
      - include: subtrees/look.yaml
      - for_each:
          name: each handle seen
          items: "{detections}"
          item: handle
          # top to bottom: from the bottom up, the base runs into the open drawer below (tried)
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
