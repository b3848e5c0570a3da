schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 915d9e9a95db5c43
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
    stamp_ns: 1760000004602404147
    t: 4.602404
    location:
    - 14
    - -9
    - 6
    position:
    - 2.1242
    - -1.2119
    - 0.978
  release:
    stamp_ns: 1760000007132759494
    t: 7.132759
    location:
    - 9
    - -7
    - 6
    position:
    - 1.4844
    - -0.9847
    - 0.9756
  circle:
    centre:
    - 1.5188
    - -1.4998
    - 0.9851
    radius: 0.6807
    axis:
    - -0.0116
    - -0.0168
    - -0.9998
    angle: 1.1416
    rms_m: 0.0078
