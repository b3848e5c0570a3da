schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: b64f4c453afc387a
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
    stamp_ns: 1760000006956852666
    t: 6.956853
    location:
    - 5
    - -1
    - 5
    position:
    - 0.8206
    - -0.1278
    - 0.7894
  release:
    stamp_ns: 1760000009559103987
    t: 9.559104
    location:
    - 4
    - -4
    - 5
    position:
    - 0.6754
    - -0.5825
    - 0.7897
  waypoints:
  - - 0.8303
    - -0.1251
    - 0.8033
  - - 0.8103
    - -0.1514
    - 0.8483
  - - 0.7973
    - -0.1975
    - 0.8654
  - - 0.7823
    - -0.2599
    - 0.9044
  - - 0.7567
    - -0.3366
    - 0.9353
  - - 0.663
    - -0.3575
    - 0.938
  - - 0.7285
    - -0.4033
    - 0.9331
  - - 0.7121
    - -0.4621
    - 0.9
  - - 0.714
    - -0.5087
    - 0.8745
  - - 0.703
    - -0.5412
    - 0.8313
  - - 0.6796
    - -0.5705
    - 0.797
  - - 0.6979
    - -0.5753
    - 0.8151
- type: pick-place
  verbs:
  - pick
  - put
  object:
    name: orange
    attributes: {}
  hand: left
  grasp:
    stamp_ns: 1760000012035327115
    t: 12.035327
    location:
    - 5
    - 1
    - 5
    position:
    - 0.803
    - 0.2823
    - 0.7923
  release:
    stamp_ns: 1760000014751648529
    t: 14.751649
    location:
    - 7
    - 1
    - 5
    position:
    - 1.1084
    - 0.2105
    - 0.7922
  waypoints:
  - - 0.8099
    - 0.2803
    - 0.8073
  - - 0.8413
    - 0.2761
    - 0.8474
  - - 0.8838
    - 0.2663
    - 0.883
  - - 0.9242
    - 0.2566
    - 0.9188
  - - 0.9748
    - 0.2356
    - 0.9292
  - - 1.0316
    - 0.251
    - 0.8875
  - - 1.069
    - 0.2266
    - 0.8553
  - - 1.0982
    - 0.2134
    - 0.8119
  - - 1.1329
    - 0.1897
    - 0.8136
