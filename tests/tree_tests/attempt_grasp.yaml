# Recovery logic of trees/subtrees/attempt_grasp.yaml, without physics (handlebt test).
tree: ../../trees/subtrees/attempt_grasp.yaml
tests:
  - name: a held grasp succeeds without letting go
    replace:
      "*": {returns: [RUNNING, SUCCESS]}
    expect:
      status: SUCCESS
      ran: [sample_grasp, approach, grasp, verify]
      not_ran: [release, retreat]

  - name: a missed grasp is let go of and backed out of, and the attempt fails with the miss as its reason
    replace:
      verify: {returns: [FAILURE], failure: missed}
      "*": {returns: [SUCCESS]}
    expect:
      status: FAILURE
      ran: [release, retreat]
      blackboard: {failure.reason: missed, failure.node: verify}

  - name: an unreachable grasp recovers before it closes the hand
    replace:
      approach: {returns: [RUNNING, RUNNING, FAILURE], failure: unreachable}
      "*": {returns: [SUCCESS]}
    expect:
      status: FAILURE
      ran: [release, retreat]
      not_ran: [grasp, verify]
      blackboard: {failure.reason: unreachable}

  - name: a recovery that fails itself still fails the attempt
    replace:
      verify: {returns: [FAILURE], failure: missed}
      retreat: {returns: [FAILURE], failure: unreachable}
      "*": {returns: [SUCCESS]}
    expect:
      status: FAILURE
      blackboard: {failure.reason: unreachable}
