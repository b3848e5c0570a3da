schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 01d224f4aecebaa3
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
    stamp_ns: 1760000002241987694
    t: 2.241988
    location:
    - 5
    - 1
    - 5
    position:
    - 0.8343
    - 0.1816
    - 0.7891
  release:
    stamp_ns: 1760000005001624680
    t: 5.001625
    location:
    - 5
    - 2
    - 5
    position:
    - 0.8812
    - 0.4463
    - 0.7896
  waypoints:
  - - 0.8729
    - 0.1779
    - 0.7968
  - - 0.8762
    - 0.2013
    - 0.8417
  - - 0.8788
    - 0.2355
    - 0.8781
  - - 0.891
    - 0.2758
    - 0.9179
  - - 0.8914
    - 0.3378
    - 0.9247
  - - 0.9085
    - 0.3855
    - 0.8946
  - - 0.9109
    - 0.3992
    - 0.8351
  - - 0.9181
    - 0.4394
    - 0.8033
  - - 0.9193
    - 0.4408
    - 0.7935
