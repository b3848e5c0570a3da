schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 1d3ded34f2ade5bc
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
    stamp_ns: 1760000002212632593
    t: 2.212633
    location:
    - 5
    - 1
    - 5
    position:
    - 0.8106
    - 0.178
    - 0.808
  release:
    stamp_ns: 1760000004979666667
    t: 4.979667
    location:
    - 5
    - 2
    - 5
    position:
    - 0.8599
    - 0.4277
    - 0.8039
  waypoints:
  - - 0.8768
    - 0.1757
    - 0.7994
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
  - - 0.928
    - 0.4695
    - 0.7909
