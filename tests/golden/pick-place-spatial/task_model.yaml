schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 8c1e128a868f8f51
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
    stamp_ns: 1760000002267934676
    t: 2.267935
    location:
    - 5
    - 1
    - 5
    position:
    - 0.8343
    - 0.1816
    - 0.7891
  release:
    stamp_ns: 1760000004989666667
    t: 4.989667
    location:
    - 5
    - 2
    - 5
    position:
    - 0.8811
    - 0.4463
    - 0.7896
  waypoints:
  - - 0.8837
    - 0.1759
    - 0.7964
  - - 0.8796
    - 0.207
    - 0.8451
  - - 0.8793
    - 0.2622
    - 0.8935
  - - 0.8933
    - 0.2981
    - 0.9289
  - - 0.906
    - 0.3622
    - 0.9105
  - - 0.9126
    - 0.3957
    - 0.8456
  - - 0.9147
    - 0.4345
    - 0.8126
  - - 0.9243
    - 0.4697
    - 0.7884
