schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 2773c57b57cb4e1c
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
    stamp_ns: 1760000001999666667
    t: 1.999667
    location:
    - 6
    - -2
    - 5
    position:
    - 1.0268
    - -0.1772
    - 0.8067
  release:
    stamp_ns: 1760000004806333333
    t: 4.806333
    location:
    - 5
    - 2
    - 5
    position:
    - 0.7711
    - 0.3701
    - 0.8099
  waypoints:
  - - 1.1077
    - -0.1779
    - 0.7893
  - - 1.0941
    - -0.1306
    - 0.8328
  - - 1.0761
    - -0.0881
    - 0.8686
  - - 1.0532
    - -0.0536
    - 0.9067
  - - 1.0175
    - 0.0032
    - 0.9444
  - - 0.9911
    - 0.0689
    - 0.9568
  - - 0.9541
    - 0.1496
    - 0.9626
  - - 0.9197
    - 0.2136
    - 0.9376
  - - 0.902
    - 0.2775
    - 0.8927
  - - 0.8684
    - 0.3304
    - 0.8512
  - - 0.8509
    - 0.3629
    - 0.8
  - - 0.8398
    - 0.3772
    - 0.7889
