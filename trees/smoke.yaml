# yaml-language-server: $schema=../handlebt.schema.json
# Smoke test of the executive on the real simulator: builds the drawer scene, lets the robot settle
# for one second of simulation time, then checks a blackboard value. The handle-opening trees
# (open_drawer, open_fridge, open_any) arrive with the behaviours.
name: smoke
scene: {preset: drawer}
blackboard:
  ready: true
root:
  sequence:
    children:
      - timeout:
          duration: 5.0
          child: {wait: {duration: 1.0}}
      - condition: {key: ready, op: "==", value: true}
