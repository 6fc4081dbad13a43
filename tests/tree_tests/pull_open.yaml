# Recovery logic of trees/subtrees/pull_open.yaml, without physics (handlebt test).
tree: ../../trees/subtrees/pull_open.yaml
tests:
  - name: a pull that opens it is checked and succeeds, still holding
    replace:
      pull: {returns: [RUNNING, RUNNING, SUCCESS], writes: {opening: {kind: drawer, opened: 0.3, handle: [0, 0, 0]}}}
      verify: {returns: [SUCCESS]}
      "*": {returns: [SUCCESS]}
    expect:
      status: SUCCESS
      ran: [pull, verify]
      not_ran: [release, retreat]

  - name: a slip lets go and backs off, and the pull fails as slipped
    replace:
      pull: {returns: [RUNNING, FAILURE], failure: slipped}
      "*": {returns: [SUCCESS]}
    expect:
      status: FAILURE
      ran: [release, retreat]
      not_ran: [verify]
      blackboard: {failure.reason: slipped}

  - name: a pull that did not open it far enough backs off too
    replace:
      verify: {returns: [FAILURE], failure: not_opened}
      "*": {returns: [SUCCESS]}
    expect:
      status: FAILURE
      ran: [release, retreat]
      blackboard: {failure.reason: not_opened}
