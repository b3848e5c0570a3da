schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 92ae362615f13474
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
    stamp_ns: 1760000002166999574
    t: 2.167
    location:
    - 6
    - -1
    - 5
    position:
    - 1.0387
    - -0.0978
    - 0.8
  release:
    stamp_ns: 1760000004931445233
    t: 4.931445
    location:
    - 5
    - 2
    - 5
    position:
    - 0.783
    - 0.4428
    - 0.8001
  waypoints:
  - - 1.0746
    - -0.1053
    - 0.8238
  - - 1.01
    - -0.0643
    - 0.8177
  - - 1.0233
    - -0.0363
    - 0.8576
  - - 0.9998
    - 0.0053
    - 0.8978
  - - 0.9781
    - 0.0609
    - 0.9158
  - - 0.9618
    - 0.1106
    - 0.9299
  - - 0.9294
    - 0.2164
    - 0.9423
  - - 0.8674
    - 0.2534
    - 0.9282
  - - 0.8824
    - 0.2737
    - 0.8844
  - - 0.8521
    - 0.3244
    - 0.8921
  - - 0.8369
    - 0.3364
    - 0.8403
  - - 0.825
    - 0.3859
    - 0.8442
  - - 0.8056
    - 0.4222
    - 0.8091
  - - 0.8218
    - 0.4354
    - 0.8131
