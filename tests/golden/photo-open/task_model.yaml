schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 53ae7b63dbde1016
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
    stamp_ns: 1760000004706333333
    t: 4.706333
    location:
    - 14
    - -9
    - 6
    position:
    - 2.1209
    - -1.213
    - 0.9809
  release:
    stamp_ns: 1760000007293000000
    t: 7.293
    location:
    - 9
    - -7
    - 6
    position:
    - 1.4845
    - -0.9801
    - 0.9762
  circle:
    centre:
    - 1.4945
    - -1.5318
    - 0.9641
    radius: 0.7025
    axis:
    - -0.0025
    - -0.007
    - 1.0
    angle: 1.1122
    rms_m: 0.0049
