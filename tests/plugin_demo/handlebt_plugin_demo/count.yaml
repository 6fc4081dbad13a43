# Look at the drawer in front of the robot and check a handle was seen, with the demo plugin's node.
name: count-handles
scene: {preset: drawer}
root:
  sequence:
    children:
      - detect_handle: {}
      - handles_seen: {at_least: 1}
