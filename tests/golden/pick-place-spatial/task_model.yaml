schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: abf15c61e1c29291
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
    - 0.8102
    - 0.1784
    - 0.8079
  release:
    stamp_ns: 1760000005069666667
    t: 5.069667
    location:
    - 5
    - 2
    - 5
    position:
    - 0.7889
    - 0.4153
    - 0.7719
  waypoints:
  - - 0.8831
    - 0.1837
    - 0.7863
  - - 0.8815
    - 0.218
    - 0.8346
  - - 0.8832
    - 0.2477
    - 0.8862
  - - 0.8745
    - 0.2863
    - 0.9304
  - - 0.8741
    - 0.3404
    - 0.8936
  - - 0.8603
    - 0.374
    - 0.8283
  - - 0.8599
    - 0.411
    - 0.7812
  - - 0.8595
    - 0.4278
    - 0.7487
