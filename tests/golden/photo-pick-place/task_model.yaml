schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: e05e0c3437734cec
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
    stamp_ns: 1760000002386333333
    t: 2.386333
    location:
    - 7
    - -1
    - 5
    position:
    - 1.0551
    - -0.0982
    - 0.8443
  release:
    stamp_ns: 1760000004866333333
    t: 4.866333
    location:
    - 5
    - 2
    - 5
    position:
    - 0.7765
    - 0.4164
    - 0.8244
  waypoints:
  - - 1.0907
    - -0.0997
    - 0.7994
  - - 1.0602
    - -0.0452
    - 0.846
  - - 1.0494
    - 0.0086
    - 0.8633
  - - 1.0266
    - 0.0516
    - 0.8919
  - - 0.9937
    - 0.091
    - 0.9221
  - - 0.9753
    - 0.1313
    - 0.9537
  - - 0.9516
    - 0.1731
    - 0.9851
  - - 0.932
    - 0.2417
    - 0.9426
  - - 0.8958
    - 0.3021
    - 0.8957
  - - 0.8699
    - 0.3768
    - 0.8496
  - - 0.8359
    - 0.4277
    - 0.8135
  - - 0.8289
    - 0.4468
    - 0.8075
