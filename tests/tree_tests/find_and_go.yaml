# Search logic of trees/subtrees/find_and_go.yaml, without physics (handlebt test).
tree: ../../trees/subtrees/find_and_go.yaml
tests:
  - name: a handle seen, reached and seen again from in front ends the search without a turn
    replace:
      "*": {returns: [SUCCESS]}
    expect:
      status: SUCCESS
      ran: [update_map, detect_handle, select_handle, go_to_handle, "still one there, seen from in front"]
      not_ran: [move_base, go_to_open_floor]

  - name: a find with no way to it is passed over, and the robot turns and looks on
    replace:
      go_to_handle: {returns: [FAILURE, SUCCESS], failure: no_path}
      "*": {returns: [SUCCESS]}
    expect:
      status: SUCCESS
      ran: [move_base, go_to_handle]
      not_ran: [go_to_open_floor]

  - name: a find that is something else seen from in front is passed over too
    replace:
      "still one there, seen from in front": {returns: [FAILURE, SUCCESS], failure: no_detection}
      "*": {returns: [SUCCESS]}
    expect:
      status: SUCCESS
      ran: [move_base]
      not_ran: [go_to_open_floor]

  - name: a whole turn that finds nothing moves to the open floor and looks again, then fails as its last look did
    replace:
      detect_handle: {returns: [FAILURE], failure: no_detection}
      "*": {returns: [SUCCESS]}
    expect:
      status: FAILURE
      ran: [move_base, go_to_open_floor]
      not_ran: [go_to_handle]
      blackboard: {failure.reason: no_detection}
