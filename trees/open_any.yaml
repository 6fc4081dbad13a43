# yaml-language-server: $schema=handlebt.schema.json
# Open whatever is in front of the robot: look, choose a handle by the policy, then open it the way its
# detected class needs. A fixed bar or a knob is grasped and pulled (a drawer straight out, a door along
# its hinge arc: the pull follows what the robot estimated it is on); a lever is grasped, pressed down
# about its shaft to draw its door's latch, and then pulled. Each class samples its own learned grasp
# model. It runs on the `cabinet` scene by default (three drawers, and a knob and a lever that open
# nothing), choosing the nearest handle; `--scene lever_door`, `--scene knob_cabinet`, `--scene fridge`
# run it elsewhere. Detections are ordered top to bottom, then left to right (on the cabinet: drawer0,
# drawer1, knob, lever, drawer2), so `--set policy=index --set index=4` opens the bottom drawer.
name: open-any
scene: {preset: cabinet, drawers: 3, decoys: 2}
parameters:
  policy: nearest             # nearest | largest | highest_score | highest | lowest | class | index | ...
  handle_class: horizontal_bar   # for policy: class
  index: 0                    # for policy: index
  # each class's learned grasp model (`handlebt bench paper --ship`); --set X_model=null samples uniformly
  lever_model: ../models/params/lever.yaml
  knob_model: ../models/params/knob.yaml
  horizontal_bar_model: ../models/params/horizontal_bar.yaml
  vertical_bar_model: ../models/params/vertical_bar.yaml
  control: compliant          # how the pull carries the hand; --set control=stiff: the baseline
root:
  retry:
    name: look again after a failed pull
    attempts: 2
    child:
      sequence:
        name: open the chosen handle
        children:
          - include: subtrees/look.yaml
          - select_handle: {policy: "${policy}", handle_class: "${handle_class}", index: "${index}"}
          - selector:
              name: open it as its class needs
              children:
                - sequence:
                    name: a lever, pressed then pulled
                    children:
                      - condition: {key: handle.class, op: "==", value: lever}
                      - retry:
                          name: up to three grasps on the lever
                          attempts: 3
                          child: {include: {file: subtrees/attempt_grasp.yaml, with: {model: "${lever_model}"}}}
                      - include: {file: subtrees/press_and_pull.yaml, with: {control: "${control}"}}
                - sequence:
                    name: a knob, pulled
                    children:
                      - condition: {key: handle.class, op: "==", value: knob}
                      - retry:
                          name: up to three grasps on the knob
                          attempts: 3
                          child: {include: {file: subtrees/attempt_grasp.yaml, with: {model: "${knob_model}"}}}
                      - include: {file: subtrees/pull_open.yaml, with: {control: "${control}"}}
                - sequence:
                    name: a horizontal bar, pulled
                    children:
                      - condition: {key: handle.class, op: "==", value: horizontal_bar}
                      - retry:
                          name: up to three grasps on the horizontal bar
                          attempts: 3
                          child: {include: {file: subtrees/attempt_grasp.yaml, with: {model: "${horizontal_bar_model}"}}}
                      - include: {file: subtrees/pull_open.yaml, with: {control: "${control}"}}
                - sequence:
                    name: a vertical bar, pulled
                    children:
                      - condition: {key: handle.class, op: "==", value: vertical_bar}
                      - retry:
                          name: up to three grasps on the vertical bar
                          attempts: 3
                          child: {include: {file: subtrees/attempt_grasp.yaml, with: {model: "${vertical_bar_model}"}}}
                      - include: {file: subtrees/pull_open.yaml, with: {control: "${control}"}}
