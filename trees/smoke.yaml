# yaml-language-server: $schema=handlebt.schema.json
# Smoke test of the executive on the real simulator: builds the drawer scene, lets the robot settle
# for one second of simulation time, then checks a blackboard value: the quickest check that an
# install works. The trees that open things are open_drawer, open_fridge and open_any.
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
