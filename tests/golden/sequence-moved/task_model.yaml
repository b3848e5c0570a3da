schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: b607a439d1a818cb
recording: sequence-moved
instruction: Okay, so I take the red apple and put it on the other side. Then pick up the orange Put it down here.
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
    stamp_ns: 1760000007051877932
    t: 7.051878
    location:
    - 5
    - -1
    - 5
    position:
    - 0.8206
    - -0.1278
    - 0.7894
  release:
    stamp_ns: 1760000009826321789
    t: 9.826322
    location:
    - 7
    - -3
    - 5
    position:
    - 1.0698
    - -0.4041
    - 0.7905
  waypoints:
  - - 0.8395
    - -0.1277
    - 0.8037
  - - 0.8458
    - -0.1517
    - 0.8491
  - - 0.8536
    - -0.1929
    - 0.8907
  - - 0.9028
    - -0.2187
    - 0.9243
  - - 0.9481
    - -0.2778
    - 0.9677
  - - 0.9837
    - -0.3006
    - 0.8953
  - - 1.0221
    - -0.3483
    - 0.8673
  - - 1.0517
    - -0.3748
    - 0.8335
  - - 1.0661
    - -0.3974
    - 0.7859
  - - 1.0911
    - -0.3941
    - 0.8104
- type: pick-place
  verbs:
  - pick
  - put
  object:
    name: orange
    attributes: {}
  hand: left
  grasp:
    stamp_ns: 1760000012369069803
    t: 12.36907
    location:
    - 5
    - 1
    - 5
    position:
    - 0.803
    - 0.2823
    - 0.7922
  release:
    stamp_ns: 1760000014976981229
    t: 14.976981
    location:
    - 7
    - 1
    - 5
    position:
    - 1.1083
    - 0.2105
    - 0.7922
  waypoints:
  - - 0.8077
    - 0.2853
    - 0.7957
  - - 0.8653
    - 0.2737
    - 0.8447
  - - 0.8919
    - 0.2694
    - 0.902
  - - 0.935
    - 0.2537
    - 0.9306
  - - 0.9998
    - 0.2345
    - 0.9064
  - - 1.0503
    - 0.2328
    - 0.8713
  - - 1.0908
    - 0.2148
    - 0.8266
  - - 1.1232
    - 0.2002
    - 0.8111
