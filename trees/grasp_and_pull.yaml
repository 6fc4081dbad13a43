# yaml-language-server: $schema=handlebt.schema.json
# One rollout of the paper's protocol: look, choose the nearest handle, sample one grasp (from the
# W-MLE model when `model` names a usable file, else uniformly in the handle's box inflated by
# `margin`), reach, close, check, pull, and check it opened. No retries: each episode is one grasp
# attempt and its outcome, the data `handlebt train` fits and `handlebt bench paper` scores.
# Works on every scene (`--scene fridge`, `knob_cabinet`, `lever_door`): pull uses the distance or the
# angle, and a lever is pressed down (its door's latch drawn) before the pull.
# It looks with the CNN detector, as the other trees do; `--set detector=oracle` (exact boxes from the
# simulator's segmentation) keeps detection errors out, the ablation `handlebt bench paper` reports.
name: grasp-and-pull
scene: {preset: drawer}
parameters:
  model: null        # e.g. --set model=runs/drawer.yaml
  margin: 0.02       # m each side of the handle box (the paper: a box "bigger than the handle")
  min_samples: 10    # attempts a model must be fitted on to be used
  spread: 1.0        # scale of the model's standard deviations (1: explore as fitted)
  detector: cnn      # cnn | oracle (an ablation)
root:
  sequence:
    name: one grasp and pull
    children:
      - detect_handle: {detector: "${detector}"}
      - select_handle: {policy: nearest}
      - sample_grasp: {model: "${model}", margin: "${margin}", min_samples: "${min_samples}", spread: "${spread}"}
      - approach: {}
      - grasp: {}
      - verify: {check: grasp}
      - selector:
          name: press a lever down first
          children:
            - condition: {key: handle.class, op: "!=", value: lever}
            - press_lever: {}
      - pull: {distance: 0.30, angle: 75.0}
      - verify: {check: opened, min_distance: 0.25, min_angle: 60.0}
