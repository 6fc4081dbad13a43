# yaml-language-server: $schema=../handlebt.schema.json
# Open what the held handle belongs to and check it opened: a drawer is pulled `distance` straight
# out, a door swung `angle` along its hinge arc (the base follows). When the pull slips or falls
# short, open the hand and back off, and fail with the pull's reason so the caller can look again.
name: pull-open
parameters:
  distance: 0.30      # m, drawers
  angle: 75.0         # deg, doors
  min_distance: 0.25  # m a drawer must be open to succeed
  min_angle: 60.0     # deg a door must be open to succeed
  control: compliant  # compliant: the hand yields to the handle; stiff: along the first estimate (the baseline)
inputs: [handle]   # the held handle (what select_handle writes)
root:
  selector:
    name: pull, else back off
    children:
      - sequence:
          name: pull and check
          children:
            - pull: {distance: "${distance}", angle: "${angle}", speed: 0.10, control: "${control}"}
            - verify: {check: opened, min_distance: "${min_distance}", min_angle: "${min_angle}"}
      - success_is_failure:
          name: back off
          child:
            sequence: [{release: {}}, {retreat: {distance: 0.10}}]
