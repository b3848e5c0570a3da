schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: b927a02b9af1552f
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
    stamp_ns: 1760000005186333333
    t: 5.186333
    location:
    - 8
    - -5
    - 5
    position:
    - 1.2479
    - -0.7407
    - 0.8173
  release:
    stamp_ns: 1760000007546333333
    t: 7.546333
    location:
    - 5
    - -2
    - 6
    position:
    - 0.7715
    - -0.245
    - 0.9778
  circle:
    centre:
    - 0.6818
    - -0.7958
    - 0.8705
    radius: 0.5702
    axis:
    - -0.0166
    - -0.0143
    - 0.9998
    angle: 1.324
    rms_m: 0.006
