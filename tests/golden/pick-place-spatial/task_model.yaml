schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: d747bc6842f5bb58
recording: pick-place-spatial
instruction: Okay, so I take the red apple and put it on the other side.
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
    stamp_ns: 1760000002356333333
    t: 2.356333
    location:
    - 5
    - 1
    - 5
    position:
    - 0.8105
    - 0.1781
    - 0.8079
  release:
    stamp_ns: 1760000005113000000
    t: 5.113
    location:
    - 6
    - 2
    - 5
    position:
    - 0.9106
    - 0.4252
    - 0.8134
  waypoints:
  - - 0.8919
    - 0.186
    - 0.7895
  - - 0.899
    - 0.2035
    - 0.8417
  - - 0.9002
    - 0.2471
    - 0.8997
  - - 0.9127
    - 0.2976
    - 0.9287
  - - 0.9336
    - 0.3673
    - 0.9214
  - - 0.9483
    - 0.4055
    - 0.8684
  - - 0.9585
    - 0.4378
    - 0.8143
  - - 0.9646
    - 0.4528
    - 0.785
