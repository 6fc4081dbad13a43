# Recovery logic of trees/subtrees/look.yaml, without physics (handlebt test).
tree: ../../trees/subtrees/look.yaml
tests:
  - name: a handle seen at the first look needs no step back
    replace:
      detect_handle: {returns: [SUCCESS]}
      move_base: {returns: [SUCCESS]}
    expect:
      status: SUCCESS
      not_ran: [move_base]

  - name: a robot that sees nothing steps back and looks again, three looks in all
    replace:
      detect_handle: {returns: [FAILURE], failure: no_detection}
      move_base: {returns: [RUNNING, SUCCESS]}
    expect:
      status: FAILURE
      ran: [move_base, "step back"]
      blackboard: {failure.reason: no_detection}

  - name: a second look that finds a handle succeeds after one step back
    replace:
      detect_handle: {returns: [FAILURE, SUCCESS], failure: no_detection, writes: {looked: true}}
      move_base: {returns: [SUCCESS], writes: {stepped: true}}
    expect:
      status: SUCCESS
      ran: [move_base]
      blackboard: {looked: true, stepped: true}
