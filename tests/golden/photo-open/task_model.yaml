schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 190824e55f62c61c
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
    stamp_ns: 1760000004601681518
    t: 4.601682
    location:
    - 14
    - -9
    - 6
    position:
    - 2.1242
    - -1.2119
    - 0.978
  release:
    stamp_ns: 1760000007199167945
    t: 7.199168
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
    - 1.5175
    - -1.5014
    - 0.9879
    radius: 0.6827
    axis:
    - -0.0144
    - -0.0201
    - -0.9997
    angle: 1.1488
    rms_m: 0.0077
