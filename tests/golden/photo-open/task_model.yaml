schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: ec94d334874f64ef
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
    stamp_ns: 1760000007199666667
    t: 7.199667
    location:
    - 9
    - -6
    - 6
    position:
    - 1.4841
    - -0.8349
    - 0.9758
  circle:
    centre:
    - 1.5267
    - -1.4855
    - 0.9888
    radius: 0.6672
    axis:
    - -0.0157
    - -0.0229
    - -0.9996
    angle: 1.1788
    rms_m: 0.0083
