# yaml-language-server: $schema=../handlebt.schema.json
# Open a latched door by its held lever: press the lever down about its shaft (drawing the latch),
# swing the door `angle` along its hinge arc with the lever still down (the base follows), and check it
# opened at least `min_angle`. The robot cannot see which way a door opens: it pulls first, and when
# the door will not come (the pull fails with `timeout`: the wrist felt it resist before it got going),
# pushes it the other way, the lever still down, just far enough to crack it open (`crack`); then it lets
# go and pushes the door open by its panel, the base short of the doorway (push_door). A pull that failed
# any other way (the lever slipped out of the fingers, the door came and stopped) says nothing of which
# way the door opens, and a push would drive a door that opens toward the robot shut, into its frame.
# When the push fails too, or is not tried, open the hand and back off, and fail with the reason so the
# caller can look again.
name: press-and-pull
parameters:
  press: 45.0       # deg the lever is turned down (latches free at about 25-35)
  angle: 75.0       # deg the door is swung
  min_angle: 60.0   # deg it must be open to succeed
  repress: 10.0     # deg the lever is pressed again before a door is pushed: the pull toward a door that opens
                    # away levers it back up a few degrees in the fingers (measured: from 39 to 32, under a 34 deg
                    # latch), and the bolt falls back into its keeper
  crack: 5.0        # deg a door that opens away is pushed holding the lever, before the hand lets go and pushes:
                    # no further, or the hand meets the doorway's jamb (at 5 deg the widest door's lever moves
                    # 7 cm back, short of the 7.5 cm from the hand's front to the wall at the least standoff)
  push_angle: 80.0  # deg it is then pushed open by its panel (the camera checks how far: the hand's own
                    # estimate can be 10-20 deg off where the hinge was out of the camera's view)
  control: compliant  # compliant: the hand yields to the door; stiff: along the first estimate (the baseline)
inputs: [handle]   # the held lever (what select_handle writes)
root:
  selector:
    name: press and pull, else back off
    children:
      - sequence:
          name: press, pull and check
          children:
            - press_lever: {angle: "${press}"}
            - pull: {angle: "${angle}", speed: 0.10, swing: toward, control: "${control}"}
            - verify: {check: opened, min_angle: "${min_angle}"}
      - sequence:
          name: it will not come toward the robot, push it
          children:
            - condition: {key: failure.reason, op: "==", value: timeout}   # a false one keeps the pull's reason
            - press_lever: {angle: "${repress}"}   # the pull that would not come let the lever turn back up
            - pull: {angle: "${crack}", speed: 0.10, swing: away, control: "${control}"}
            - release: {}
            - retreat: {distance: 0.08, lift: 0.03}   # clear of the lever as it springs up
            - push_door: {angle: "${push_angle}", speed: 0.05}
            - verify: {check: opened, min_angle: "${min_angle}"}
      - success_is_failure:
          name: back off
          child:   # raised first, as after the crack: the lever let go of springs up against the upper finger
            sequence: [{release: {}}, {retreat: {distance: 0.10, lift: 0.03}}]
