# yaml-language-server: $schema=../handlebt.schema.json
# Find a handle of a class and go to it. Turn on the spot and look (zoomed: handles metres away are small),
# mapping the floor from each look's depth, until a handle of `handle_class` is seen that the base can stand in
# front of; drive round everything mapped
# to stand there, and look again to make sure it is one (up to `looks` looks, `turn` degrees apart: a full
# turn by default). A handle with no way to it (a false find in a wall's corner, or one the map blocks), a
# drive that stops short and a find that, seen from in front, is something else (the end of a drawer's bar
# taken for a lever from afar) are passed over: the robot turns and looks on. When a whole turn finds none, the
# robot drives to the middle of the open floor it has seen and turns and looks again from there (`rounds` in
# all). Fails as its last try did.
name: find-and-go
parameters:
  handle_class: vertical_bar   # the class to look for: horizontal_bar, vertical_bar, knob or lever
  looks: 8                     # looks in a round
  turn: 45.0                   # degrees turned between looks
  rounds: 3                    # rounds of looks, each from elsewhere
  distance: 0.80               # m in front of the handle the base stops
root:
  retry:
    name: look round here, else from the middle of the open floor
    attempts: "${rounds}"
    child:
      selector:
        name: look round, else move
        children:
          - retry:
              name: turn and look until one is seen and reached
              attempts: "${looks}"
              child:
                selector:
                  name: look, else turn
                  children:
                    - sequence:
                        name: look for one
                        children:
                          - update_map: {}
                          - detect_handle: {zoom: true}
                          - select_handle: {policy: class, handle_class: "${handle_class}"}
                          - go_to_handle: {distance: "${distance}"}
                          - detect_handle: {}
                          - select_handle:
                              name: still one there, seen from in front
                              policy: class
                              handle_class: "${handle_class}"
                    - success_is_failure:
                        name: turn
                        child: {move_base: {turn: "${turn}"}}
          - success_is_failure:
              name: move to look from elsewhere
              child: {go_to_open_floor: {}}
