# trees/open_in_kitchen.yaml asked for something a kitchen does not have (handlebt test): it fails, saying so.
tree: ../../trees/open_in_kitchen.yaml
with: {target: sink}
tests:
  - name: no branch runs, and the failure names the targets
    replace:  # every skill of every branch; the default branch's `failure` leaf left as it is
      "*_handle": {returns: [SUCCESS]}
      "*_map": {returns: [SUCCESS]}
    expect:
      status: FAILURE
      not_ran: [go_to_handle, update_map]
      blackboard: {failure.node: "the target is none of fridge, drawer, cupboard, door", failure.reason: scripted}
