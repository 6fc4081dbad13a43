# yaml-language-server: $schema=handlebt.schema.json
# Open one kind of fixture of a kitchen from wherever the robot starts, `--set target=...`: fridge (its
# vertical bar), drawer (a bar of the counter's drawers), cupboard (its knob) or door (the tall cupboard's
# lever). Turn and look until such a handle is seen, mapping the floor as it looks; drive round everything
# mapped to stand in front of it; then open it the way its class needs (as open_fridge, open_drawer,
# open_knob_cabinet and open_lever_door do), looking again from there. Each target is its own subtree,
# subtrees/kitchen_TARGET.yaml. The robot is told only the kind of thing to open, never where it is.
name: open-in-kitchen
scene: {preset: kitchen}
parameters:
  target: fridge       # fridge | drawer | cupboard | door
  control: compliant   # how the pull carries the hand; --set control=stiff: the baseline
root:
  switch:
    name: open what was asked for
    variable: "${target}"
    cases: [fridge, drawer, cupboard, door]
    children:
      - include: {file: subtrees/kitchen_fridge.yaml, with: {control: "${control}"}}
      - include: {file: subtrees/kitchen_drawer.yaml, with: {control: "${control}"}}
      - include: {file: subtrees/kitchen_cupboard.yaml, with: {control: "${control}"}}
      - include: {file: subtrees/kitchen_door.yaml, with: {control: "${control}"}}
      - failure: {name: "the target is none of fridge, drawer, cupboard, door"}
