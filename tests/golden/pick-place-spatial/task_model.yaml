schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 4c707bf417730563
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
    stamp_ns: 1760000002419666667
    t: 2.419667
    location:
    - 5
    - 1
    - 5
    position:
    - 0.8104
    - 0.1782
    - 0.8079
  release:
    stamp_ns: 1760000005099666667
    t: 5.099667
    location:
    - 6
    - 2
    - 5
    position:
    - 0.9111
    - 0.4263
    - 0.815
  waypoints:
  - - 0.8831
    - 0.1837
    - 0.7863
  - - 0.8951
    - 0.2214
    - 0.8408
  - - 0.9142
    - 0.2552
    - 0.8997
  - - 0.9204
    - 0.2967
    - 0.9493
  - - 0.9371
    - 0.3469
    - 0.9277
  - - 0.941
    - 0.3773
    - 0.8798
  - - 0.9522
    - 0.4167
    - 0.8371
  - - 0.9612
    - 0.4543
    - 0.7964
  - - 0.9646
    - 0.4528
    - 0.785
