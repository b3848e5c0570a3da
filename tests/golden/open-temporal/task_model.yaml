schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 4757caf842569a0f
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
    stamp_ns: 1760000007596333333
    t: 7.596333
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
    - 0.6774
    - -0.8142
    - 0.8411
    radius: 0.6059
    axis:
    - -0.0608
    - -0.0685
    - 0.9958
    angle: 1.2961
    rms_m: 0.0106
