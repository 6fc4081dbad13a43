# yaml-language-server: $schema=../handlebt.schema.json
# Look for handles, up to `attempts` times; after a look that finds none, move the base `forward`
# (negative: back) so the next look sees the scene from elsewhere (a learned detector that misses a handle
# from one viewpoint misses it again from the same one). Fails with no_detection when every look did.
name: look
parameters:
  attempts: 3   # looks in all
  forward: -0.15  # m the base drives between looks (negative: backwards)
root:
  retry:
    name: look, stepping back between looks
    attempts: "${attempts}"
    child:
      selector:
        name: look, else step back
        children:
          - detect_handle: {}
          - success_is_failure:
              name: step back
              child: {move_base: {forward: "${forward}"}}
