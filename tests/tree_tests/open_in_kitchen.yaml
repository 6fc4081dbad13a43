# The target switch of trees/open_in_kitchen.yaml, without physics (handlebt test): a door is opened by its lever.
tree: ../../trees/open_in_kitchen.yaml
with: {target: door}
tests:
  - name: the door's branch runs, and only it
    replace:
      "*": {returns: [SUCCESS]}
    expect:
      status: SUCCESS
      ran: [press_lever, go_to_handle]
      not_ran: ["the target is none of fridge, drawer, cupboard, door"]
