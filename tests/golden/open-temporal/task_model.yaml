schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: caf978759c420881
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
    stamp_ns: 1760000005126333333
    t: 5.126333
    location:
    - 8
    - -6
    - 5
    position:
    - 1.2394
    - -0.7506
    - 0.8247
  release:
    stamp_ns: 1760000007566333333
    t: 7.566333
    location:
    - 5
    - -2
    - 5
    position:
    - 0.7703
    - -0.2437
    - 0.8193
  circle:
    centre:
    - 0.6805
    - -0.7977
    - 0.8697
    radius: 0.5722
    axis:
    - -0.0174
    - -0.0156
    - 0.9997
    angle: 1.3156
    rms_m: 0.0061
