# yaml-language-server: $schema=../handlebt.schema.json
# One grasp attempt on the selected handle (blackboard `handle`): sample a grasp position in the
# handle's frame (from `model` when it names a usable W-MLE model, else uniformly), reach it, close the hand and check that both fingers hold. When any step fails the
# recovery opens the hand and backs off, so the next attempt starts clear, and the attempt still
# fails with its own reason (`failure.reason`) for the enclosing retry.
name: attempt-grasp
parameters:
  model: null       # a W-MLE grasp model file (relative to the top-level tree); null: uniform
  spread: 0.5       # sample the model at half its fitted spread: use what was learned, nearer the mean
  margin: 0.01      # m the handle box is inflated by for uniform sampling
  force: 40.0       # N per finger
inputs: [handle]   # the handle to grasp (what select_handle writes)
root:
  selector:
    name: attempt, else recover
    children:
      - sequence:
          name: attempt
          children:
            - sample_grasp: {model: "${model}", spread: "${spread}", margin: "${margin}"}
            - approach: {pre_grasp: 0.10, speed: 0.10}
            - grasp: {force: "${force}"}
            - verify: {check: grasp}
      - success_is_failure:
          name: recover
          child:
            sequence: [{release: {}}, {retreat: {distance: 0.10}}]
