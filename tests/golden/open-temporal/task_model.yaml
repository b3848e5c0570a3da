schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 0bdc1dda4e781ff0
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
    stamp_ns: 1760000005059847382
    t: 5.059847
    location:
    - 8
    - -5
    - 5
    position:
    - 1.2493
    - -0.7413
    - 0.8182
  release:
    stamp_ns: 1760000007493000000
    t: 7.493
    location:
    - 5
    - -2
    - 5
    position:
    - 0.7707
    - -0.2447
    - 0.8188
  circle:
    centre:
    - 0.6657
    - -0.8255
    - 0.8488
    radius: 0.6185
    axis:
    - -0.048
    - -0.0598
    - 0.9971
    angle: 1.2485
    rms_m: 0.0107
