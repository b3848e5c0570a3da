schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 482a7485ea3355ae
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
    stamp_ns: 1760000005058180715
    t: 5.058181
    location:
    - 8
    - -5
    - 5
    position:
    - 1.2493
    - -0.7413
    - 0.8182
  release:
    stamp_ns: 1760000007611511392
    t: 7.611511
    location:
    - 5
    - -2
    - 5
    position:
    - 0.7707
    - -0.2439
    - 0.816
  circle:
    centre:
    - 0.6777
    - -0.814
    - 0.8414
    radius: 0.6055
    axis:
    - -0.0605
    - -0.0681
    - 0.9958
    angle: 1.2773
    rms_m: 0.0106
