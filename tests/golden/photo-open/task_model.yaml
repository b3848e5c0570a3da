schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: aff6fa089a3b45a2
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
    stamp_ns: 1760000004601980438
    t: 4.60198
    location:
    - 14
    - -9
    - 6
    position:
    - 2.1242
    - -1.2119
    - 0.978
  release:
    stamp_ns: 1760000007216965184
    t: 7.216965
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
    - 1.5173
    - -1.5016
    - 0.988
    radius: 0.683
    axis:
    - -0.0145
    - -0.0202
    - -0.9997
    angle: 1.1006
    rms_m: 0.0077
