schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: bdb8f68f25e46221
recording: pick-place-raw
instruction: Pick up the orange and put it down over there.
frame: world
tasks:
- type: pick-place
  verbs:
  - pick
  - put
  object:
    name: orange
    attributes: {}
  hand: left
  grasp:
    stamp_ns: 1760000001915372012
    t: 1.915372
    location:
    - 6
    - -2
    - 5
    position:
    - 1.0269
    - -0.1773
    - 0.8071
  release:
    stamp_ns: 1760000004729666667
    t: 4.729667
    location:
    - 5
    - -3
    - 5
    position:
    - 0.7933
    - -0.4032
    - 0.8095
  waypoints:
  - - 1.0806
    - -0.1936
    - 0.8046
  - - 1.0498
    - -0.2237
    - 0.8602
  - - 1.0092
    - -0.2444
    - 0.8983
  - - 0.9902
    - -0.2726
    - 0.9357
  - - 0.9634
    - -0.3153
    - 0.9216
  - - 0.9377
    - -0.3373
    - 0.9601
  - - 0.9097
    - -0.3676
    - 0.9199
  - - 0.8758
    - -0.396
    - 0.8544
  - - 0.8419
    - -0.4214
    - 0.8172
  - - 0.84
    - -0.4304
    - 0.8084
