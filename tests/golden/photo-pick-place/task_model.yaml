schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 4a5bc0ced457497d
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
    stamp_ns: 1760000002406333333
    t: 2.406333
    location:
    - 7
    - -1
    - 5
    position:
    - 1.0551
    - -0.0982
    - 0.8443
  release:
    stamp_ns: 1760000004793000000
    t: 4.793
    location:
    - 7
    - -3
    - 5
    position:
    - 1.0559
    - -0.4062
    - 0.8373
  waypoints:
  - - 1.0907
    - -0.0997
    - 0.7994
  - - 1.0886
    - -0.1319
    - 0.848
  - - 1.1016
    - -0.1762
    - 0.896
  - - 1.0957
    - -0.2324
    - 0.9576
  - - 1.1009
    - -0.274
    - 0.9866
  - - 1.1144
    - -0.3092
    - 0.9179
  - - 1.1162
    - -0.3523
    - 0.883
  - - 1.1252
    - -0.3904
    - 0.8379
  - - 1.1177
    - -0.4277
    - 0.7976
  - - 1.1187
    - -0.4269
    - 0.8061
