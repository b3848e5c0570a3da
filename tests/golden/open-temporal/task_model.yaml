schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 4c2b9d6c0e1e122c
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
    stamp_ns: 1760000007383657016
    t: 7.383657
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
    - 0.6758
    - -0.8186
    - 0.8636
    radius: 0.6064
    axis:
    - -0.0269
    - -0.048
    - 0.9985
    angle: 1.2872
    rms_m: 0.01
