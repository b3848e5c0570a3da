schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 1e916c761d9cbbf9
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
    stamp_ns: 1760000002159203702
    t: 2.159204
    location:
    - 6
    - -1
    - 5
    position:
    - 1.0384
    - -0.0977
    - 0.8002
  release:
    stamp_ns: 1760000004945995114
    t: 4.945995
    location:
    - 5
    - 2
    - 5
    position:
    - 0.783
    - 0.4427
    - 0.8002
  waypoints:
  - - 1.0793
    - -0.1202
    - 0.8214
  - - 1.0502
    - -0.086
    - 0.7917
  - - 1.0443
    - -0.0426
    - 0.8511
  - - 1.0122
    - -0.0093
    - 0.8722
  - - 0.9794
    - 0.0192
    - 0.8998
  - - 0.9782
    - 0.1001
    - 0.9039
  - - 0.9509
    - 0.1225
    - 0.9462
  - - 0.9176
    - 0.1797
    - 0.9482
  - - 0.9064
    - 0.2284
    - 0.9358
  - - 0.8866
    - 0.2805
    - 0.9436
  - - 0.8573
    - 0.3046
    - 0.8907
  - - 0.8378
    - 0.3648
    - 0.8663
  - - 0.8197
    - 0.3939
    - 0.824
  - - 0.801
    - 0.4459
    - 0.8077
  - - 0.8142
    - 0.4345
    - 0.8122
