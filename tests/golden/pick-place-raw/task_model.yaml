schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: a2e3c5d381b361ec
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
    stamp_ns: 1760000004896333333
    t: 4.896333
    location:
    - 5
    - 2
    - 5
    position:
    - 0.7713
    - 0.3702
    - 0.81
  waypoints:
  - - 1.1108
    - -0.1743
    - 0.7862
  - - 1.0842
    - -0.1314
    - 0.8211
  - - 1.0491
    - -0.0351
    - 0.8794
  - - 1.0061
    - 0.0607
    - 0.9372
  - - 0.9822
    - 0.0972
    - 0.9712
  - - 0.9544
    - 0.1597
    - 0.9379
  - - 0.9208
    - 0.2096
    - 0.904
  - - 0.8883
    - 0.2639
    - 0.8635
  - - 0.8678
    - 0.328
    - 0.8336
  - - 0.8525
    - 0.3594
    - 0.7977
  - - 0.8473
    - 0.3849
    - 0.7896
