schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 9d8a80c2993b9620
recording: sequence-moved
instruction: Okay, so I take the red apple and put it on the other side. Then pick up the orange Put it down here.
frame: world
tasks:
- type: pick-place
  verbs:
  - take
  - put
  object:
    name: apple
    attributes:
      color: red
  hand: left
  grasp:
    stamp_ns: 1760000007051877932
    t: 7.051878
    location:
    - 5
    - -1
    - 5
    position:
    - 0.8206
    - -0.1278
    - 0.7894
  release:
    stamp_ns: 1760000009831070660
    t: 9.831071
    location:
    - 5
    - 0
    - 5
    position:
    - 0.8007
    - 0.0755
    - 0.7881
  waypoints:
  - - 0.8395
    - -0.1277
    - 0.8037
  - - 0.8103
    - -0.0887
    - 0.8495
  - - 0.8126
    - -0.0625
    - 0.9045
  - - 0.8104
    - -0.0316
    - 0.9558
  - - 0.8087
    - 0.0062
    - 0.9018
  - - 0.7994
    - 0.0448
    - 0.8677
  - - 0.7959
    - 0.0679
    - 0.821
  - - 0.8191
    - 0.0857
    - 0.8104
- type: pick-place
  verbs:
  - pick
  - put
  object:
    name: orange
    attributes: {}
  hand: left
  grasp:
    stamp_ns: 1760000012369067227
    t: 12.369067
    location:
    - 5
    - 1
    - 5
    position:
    - 0.8029
    - 0.2823
    - 0.7922
  release:
    stamp_ns: 1760000014977400525
    t: 14.977401
    location:
    - 5
    - -3
    - 5
    position:
    - 0.7993
    - -0.4483
    - 0.7921
  waypoints:
  - - 0.8077
    - 0.2853
    - 0.7957
  - - 0.7995
    - 0.2213
    - 0.8252
  - - 0.8002
    - 0.1506
    - 0.8717
  - - 0.8006
    - 0.0747
    - 0.902
  - - 0.8081
    - 0.0177
    - 0.9125
  - - 0.7989
    - -0.036
    - 0.931
  - - 0.8004
    - -0.0871
    - 0.9214
  - - 0.7618
    - -0.1424
    - 0.9558
  - - 0.7948
    - -0.2025
    - 0.9063
  - - 0.8048
    - -0.2908
    - 0.8713
  - - 0.8006
    - -0.339
    - 0.8548
  - - 0.8028
    - -0.4021
    - 0.8279
  - - 0.798
    - -0.4478
    - 0.8083
  - - 0.814
    - -0.4592
    - 0.8111
