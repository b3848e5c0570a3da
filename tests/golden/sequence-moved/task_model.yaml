schema: foa.task_model/v1
foa_version: 0.1.0
inputs_sha256: 7f16b44d3978aaf8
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
    stamp_ns: 1760000007096795611
    t: 7.096796
    location:
    - 5
    - -1
    - 5
    position:
    - 0.8206
    - -0.1278
    - 0.7894
  release:
    stamp_ns: 1760000009700042952
    t: 9.700043
    location:
    - 4
    - -4
    - 5
    position:
    - 0.6756
    - -0.5826
    - 0.7894
  waypoints:
  - - 0.8137
    - -0.1217
    - 0.8004
  - - 0.822
    - -0.1766
    - 0.8517
  - - 0.7721
    - -0.2728
    - 0.9126
  - - 0.7374
    - -0.3372
    - 0.926
  - - 0.722
    - -0.4426
    - 0.9
  - - 0.7077
    - -0.5092
    - 0.8384
  - - 0.6834
    - -0.5628
    - 0.8105
  - - 0.6987
    - -0.5735
    - 0.8115
- type: pick-place
  verbs:
  - pick
  - put
  object:
    name: orange
    attributes: {}
  hand: left
  grasp:
    stamp_ns: 1760000012261632678
    t: 12.261633
    location:
    - 5
    - 1
    - 5
    position:
    - 0.8029
    - 0.2823
    - 0.7923
  release:
    stamp_ns: 1760000014913000000
    t: 14.913
    location:
    - 7
    - 1
    - 5
    position:
    - 1.1083
    - 0.2105
    - 0.7923
  waypoints:
  - - 0.8187
    - 0.2687
    - 0.8145
  - - 0.8489
    - 0.2778
    - 0.8582
  - - 0.8901
    - 0.269
    - 0.9006
  - - 0.9527
    - 0.2459
    - 0.9253
  - - 1.0178
    - 0.2274
    - 0.8964
  - - 1.0616
    - 0.2249
    - 0.8672
  - - 1.0957
    - 0.2144
    - 0.8145
  - - 1.1142
    - 0.187
    - 0.8019
