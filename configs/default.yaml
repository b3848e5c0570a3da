# foa defaults. Every key is documented as "(type) meaning".
# Precedence: this file, then --config FILE.yaml, then --set section.key=value.
# `foa config` prints the resolved config.

recording:
  topics:
    colour: /rgb/image_raw                        # (str) sensor_msgs/Image colour topic
    colour_compressed: /rgb/image_raw/compressed  # (str) sensor_msgs/CompressedImage colour topic, tried when `colour` is missing
    depth: /depth_to_rgb/image_raw                # (str) depth registered to colour, 16UC1 mm or 32FC1 m
    camera_info: /rgb/camera_info                 # (str) sensor_msgs/CameraInfo of the colour camera
    skeleton: /body_tracking_data                 # (str) visualization_msgs/MarkerArray of the Kinect body tracker
    tf: /tf                                       # (str) tf2_msgs/TFMessage, looked up at each message's stamp
    tf_static: /tf_static                         # (str) tf2_msgs/TFMessage, static transforms
    transcript: /transcript                       # (str) std_msgs/String, joined in time order
    detections: /detections                       # (str) vision_msgs/Detection2DArray from an upstream detector (optional)
  env_frame: world             # (str) environment frame; when the TF tree lacks it, the colour camera's frame is used
  depth_pair_tolerance_s: 0.05 # (float) a depth image pairs with the colour image nearest in stamp, within this many seconds
  skeleton_max_gap_s: 0.25     # (float) the skeleton is interpolated across gaps up to this many seconds, else no sample
  body_id: null                # (int|null) body to follow; null takes the body nearest the camera
  handtip_left: 9              # (int) Azure Kinect Body Tracking joint index of HANDTIP_LEFT
  handtip_right: 16            # (int) joint index of HANDTIP_RIGHT
  salvage: false               # (bool) process the readable part of a truncated recording instead of refusing it

parse:
  backend: auto            # (str) auto | stanza | spacy; auto takes stanza where its English models are installed
  # The knowledge database (paper III-C): task-related verb (lemma) -> task type.
  # The paper's verbs first; the rest are how people also say it.
  verbs:
    pick: pick-place
    lift: pick-place
    grab: pick-place
    grasp: pick-place
    take: pick-place
    place: pick-place
    put: pick-place
    set: pick-place
    move: pick-place
    bring: pick-place
    carry: pick-place
    release: pick-place
    drop: pick-place
    get: pick-place
    fetch: pick-place
    hand: pick-place
    relocate: pick-place
    transfer: pick-place
    throw: pick-place
    toss: pick-place
    lay: pick-place
    stick: pick-place
    return: pick-place
    position: pick-place
    deposit: pick-place
    # Household verbs whose object is picked up and placed in a sink, an oven or a fridge (ALFRED's goals).
    wash: pick-place
    rinse: pick-place
    clean: pick-place
    heat: pick-place
    warm: pick-place
    cook: pick-place
    microwave: pick-place
    chill: pick-place
    cool: pick-place
    trash: pick-place
    open: rotate-linkage
    close: rotate-linkage
    shut: rotate-linkage
    rotate: rotate-linkage
    turn: rotate-linkage
    slide: slide
    pull: slide
    push: slide
  # The object refines the task (paper V-B): task type -> {object name or head noun: task type}.
  object_tasks:
    rotate-linkage: {drawer: slide, sliding door: slide, window: slide}
    slide: {door: rotate-linkage, fridge: rotate-linkage, refrigerator: rotate-linkage, microwave: rotate-linkage}
  colors: [red, yellow, green, cyan, blue, magenta, black, white]   # (list) the attribute FoA's colour set (paper III-B-1)
  # Multi-word object names kept whole, though a tagger would split them ("can" as a verb).
  names: [chips can, potted meat can, cracker box, gelatin box, sugar box, pudding box, bleach cleanser,
          mustard bottle, tomato soup can, tuna fish can, master chef can, coffee can, spray bottle,
          soap bar, remote control, credit card, cell phone, alarm clock, butter knife, wine bottle,
          tissue box, key chain, baseball bat, tennis racket, teddy bear, hair drier, potted plant,
          cutting board, soap bottle, paper towel, toilet paper, dish sponge, salt shaker, pepper shaker]
  quantity_nouns: [set, piece, slice, bunch, pair, couple, handful, bit, chunk, bar, pack, packet, loaf, bag, stack, pile, lot, wedge, cluster, head, section, half]  # (list) "two sets of keys" targets the keys
  part_nouns: [door, handle, lid, cap, knob, top]     # (list) "the door of the fridge" targets the fridge
  fillers: [um, uh, er, erm, hmm, uhm, mm]            # (list) dropped before parsing
