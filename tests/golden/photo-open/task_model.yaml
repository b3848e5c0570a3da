schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 1c48859f56df160e
recording: photo-open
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
    stamp_ns: 1760000004608647105
    t: 4.608647
    location:
    - 14
    - -9
    - 6
    position:
    - 2.1242
    - -1.2119
    - 0.978
  release:
    stamp_ns: 1760000007214384249
    t: 7.214384
    location:
    - 9
    - -6
    - 6
    position:
    - 1.484
    - -0.8346
    - 0.9758
  circle:
    centre:
    - 1.5258
    - -1.4865
    - 0.9896
    radius: 0.6686
    axis:
    - -0.0165
    - -0.0237
    - -0.9996
    angle: 1.1276
    rms_m: 0.0083
