schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 0a449e0853e2912f
recording: photo-pick-place
instruction: Pick up the orange. And place it over there.
frame: world
tasks:
- type: pick-place
  verbs:
  - pick
  - place
  object:
    name: orange
    attributes: {}
  hand: left
  grasp:
    stamp_ns: 1760000002353000000
    t: 2.353
    location:
    - 7
    - -1
    - 5
    position:
    - 1.0551
    - -0.0985
    - 0.8444
  release:
    stamp_ns: 1760000004836333333
    t: 4.836333
    location:
    - 5
    - 3
    - 5
    position:
    - 0.7829
    - 0.4573
    - 0.8314
  waypoints:
  - - 1.0905
    - -0.0998
    - 0.7992
  - - 1.078
    - -0.0571
    - 0.827
  - - 1.0459
    - -0.0181
    - 0.8697
  - - 1.0226
    - 0.0377
    - 0.9115
  - - 0.997
    - 0.077
    - 0.9349
  - - 0.9625
    - 0.1499
    - 0.9621
  - - 0.9503
    - 0.2048
    - 0.957
  - - 0.91
    - 0.2882
    - 0.927
  - - 0.8739
    - 0.3486
    - 0.8819
  - - 0.8573
    - 0.4036
    - 0.8415
  - - 0.8347
    - 0.4431
    - 0.8044
  - - 0.8289
    - 0.4468
    - 0.8074
