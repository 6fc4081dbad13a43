# yaml-language-server: $schema=handlebt.schema.json
# Open the fridge of a kitchen from wherever the robot starts: turn and look until a fridge's handle (a
# vertical bar) is seen, mapping the floor as it looks; drive round everything mapped to stand in front of it;
# then open it as open_fridge does (look again from there, up to three grasps, swing the door 75 degrees, check
# it is open at least 60). A failed pull backs off and looks again: two rounds in all.
name: open-fridge-in-kitchen
scene: {preset: kitchen}
parameters:
  model: ../models/params/vertical_bar.yaml   # the learned fridge-handle model; --set model=null: uniform
  control: compliant   # how the pull carries the hand; --set control=stiff: the baseline
root:
  include: {file: subtrees/kitchen_fridge.yaml, with: {model: "${model}", control: "${control}"}}
