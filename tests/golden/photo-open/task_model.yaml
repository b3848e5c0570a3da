schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: c0e6ea45008a4913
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
    stamp_ns: 1760000004542404147
    t: 4.542404
    location:
    - 14
    - -9
    - 6
    position:
    - 2.1242
    - -1.2119
    - 0.978
  release:
    stamp_ns: 1760000007147774460
    t: 7.147774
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
    - 1.5182
    - -1.501
    - 0.9886
    radius: 0.6821
    axis:
    - 0.0143
    - 0.0214
    - 0.9997
    angle: 1.1491
    rms_m: 0.0076
