schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 999ca4add10c6853
recording: open-temporal
instruction: Could you open the fridge?
frame: world
tasks:
- type: rotate-linkage
  verbs:
  - open
  object:
    name: fridge
    attributes: {}
  hand: right
  grasp:
    stamp_ns: 1760000005089666667
    t: 5.089667
    location:
    - 8
    - -5
    - 5
    position:
    - 1.2501
    - -0.7407
    - 0.8173
  release:
    stamp_ns: 1760000007629666667
    t: 7.629667
    location:
    - 5
    - -2
    - 6
    position:
    - 0.7712
    - -0.2394
    - 0.9762
  circle:
    centre:
    - 0.6871
    - -0.7917
    - 0.8715
    radius: 0.5649
    axis:
    - -0.016
    - -0.0122
    - 0.9998
    angle: 1.319
    rms_m: 0.0059
