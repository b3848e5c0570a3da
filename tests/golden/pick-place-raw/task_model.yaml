schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: ff08748d5250a95f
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
    stamp_ns: 1760000001889919745
    t: 1.88992
    location:
    - 6
    - -2
    - 5
    position:
    - 1.0557
    - -0.1767
    - 0.7922
  release:
    stamp_ns: 1760000004885642349
    t: 4.885642
    location:
    - 5
    - -3
    - 5
    position:
    - 0.8156
    - -0.4129
    - 0.7924
  waypoints:
  - - 1.0846
    - -0.1983
    - 0.7983
  - - 1.0595
    - -0.2142
    - 0.8387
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
  - - 0.8474
    - -0.4313
    - 0.8062
