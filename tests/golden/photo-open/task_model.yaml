schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 00f535820173f1d8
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
    stamp_ns: 1760000007322977288
    t: 7.322977
    location:
    - 9
    - -6
    - 6
    position:
    - 1.4842
    - -0.8352
    - 0.9759
  circle:
    centre:
    - 1.5247
    - -1.4878
    - 0.9895
    radius: 0.6701
    axis:
    - -0.0166
    - -0.0235
    - -0.9996
    angle: 1.1577
    rms_m: 0.0084
