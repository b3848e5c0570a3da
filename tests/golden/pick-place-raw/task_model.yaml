schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 0453ca16b4481452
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
    stamp_ns: 1760000001912169158
    t: 1.912169
    location:
    - 6
    - -2
    - 5
    position:
    - 1.0556
    - -0.1767
    - 0.7922
  release:
    stamp_ns: 1760000004903000000
    t: 4.903
    location:
    - 5
    - -3
    - 5
    position:
    - 0.8155
    - -0.4129
    - 0.7925
  waypoints:
  - - 1.0878
    - -0.1927
    - 0.8111
  - - 1.0556
    - -0.239
    - 0.849
  - - 1.0483
    - -0.1935
    - 0.9088
  - - 1.033
    - -0.2467
    - 0.9032
  - - 1.0059
    - -0.2816
    - 0.9282
  - - 0.9616
    - -0.3011
    - 0.9548
  - - 0.8942
    - -0.3342
    - 0.9285
  - - 0.9066
    - -0.3656
    - 0.866
  - - 0.8659
    - -0.3995
    - 0.8678
  - - 0.8603
    - -0.4441
    - 0.8349
  - - 0.8204
    - -0.4273
    - 0.8024
  - - 0.8653
    - -0.4085
    - 0.7989
