schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 44294f4679912ee1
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
    stamp_ns: 1760000002103000000
    t: 2.103
    location:
    - 6
    - -2
    - 5
    position:
    - 1.0269
    - -0.1772
    - 0.8067
  release:
    stamp_ns: 1760000004793000000
    t: 4.793
    location:
    - 5
    - 2
    - 5
    position:
    - 0.7712
    - 0.3702
    - 0.81
  waypoints:
  - - 1.1108
    - -0.1743
    - 0.7862
  - - 1.0929
    - -0.1287
    - 0.8233
  - - 1.0373
    - -0.0056
    - 0.8944
  - - 1.0087
    - 0.0411
    - 0.935
  - - 0.9769
    - 0.0897
    - 0.9651
  - - 0.9519
    - 0.1437
    - 0.9466
  - - 0.9243
    - 0.1875
    - 0.9127
  - - 0.9003
    - 0.259
    - 0.8781
  - - 0.8747
    - 0.3124
    - 0.828
  - - 0.8526
    - 0.3649
    - 0.8001
  - - 0.8398
    - 0.3772
    - 0.7889
