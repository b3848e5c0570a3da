schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: e04fe83bd7df9727
recording: open-temporal
instruction: Could you open the fridge?
frame: world
tasks:
- type: rotate-linkage
  verbs:
  - open
  object:
    name: fridge
    attributes: {}
  hand: right
  grasp:
    stamp_ns: 1760000005058180715
    t: 5.058181
    location:
    - 8
    - -5
    - 5
    position:
    - 1.2493
    - -0.7413
    - 0.8182
  release:
    stamp_ns: 1760000007599446880
    t: 7.599447
    location:
    - 5
    - -2
    - 5
    position:
    - 0.7707
    - -0.2447
    - 0.8198
  circle:
    centre:
    - 0.6741
    - -0.8166
    - 0.8425
    radius: 0.6094
    axis:
    - -0.0585
    - -0.0661
    - 0.9961
    angle: 1.2762
    rms_m: 0.0107
