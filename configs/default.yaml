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
    imu: /imu                                     # (str) sensor_msgs/Imu (optional): where the environment frame is the camera's, its gravity says which way is up
  env_frame: world             # (str) environment frame; when the TF tree lacks it, the colour camera's frame is used
  depth_pair_tolerance_s: 0.05 # (float) a depth image pairs with the colour image nearest in stamp, within this many seconds
  skeleton_max_gap_s: 0.25     # (float) the skeleton is interpolated across gaps up to this many seconds, else no sample
  body_id: null                # (int|null) body to follow; null takes the body nearest the camera
  handtip_left: 9              # (int) Azure Kinect Body Tracking joint index of HANDTIP_LEFT
  handtip_right: 16            # (int) joint index of HANDTIP_RIGHT
  salvage: false               # (bool) process the readable part of a truncated recording instead of refusing it
  hands: auto                  # (str) auto: without a skeleton topic, the hands MediaPipe finds in the colour images (lifted with the depth) are the skeleton; mediapipe: always; none: never
  hands_min_confidence: 0.5    # (float) MediaPipe Hands' palm detection confidence to take a hand (its own default)
  hands_window_px: 5           # (int) a landmark's depth is read in this square around its pixel (a fingertip is 10-20 px wide at 1 m, 720p)
  hands_depth_band_m: 0.02     # (float) of the window's depths, those within this of its nearest tenth are the hand's (a finger is 1-2 cm thick)
  hands_pose: true             # (bool) with the hands, MediaPipe Pose's body (shoulders, elbows, hips, head): select keeps the forearm's points out of an object's
  hands_pose_min_visibility: 0.5  # (float) a Pose landmark counts where MediaPipe's visibility is at least this
  plane_hand_length_m: 0.09    # (float) without depth (a plain video), lengths are in units of the hand's apparent size: its wrist-to-middle-knuckle length (median, px) stands for this many metres (an adult's is 8.5-10 cm)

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
    give: pick-place
    deliver: pick-place
    relocate: pick-place
    transfer: pick-place
    throw: pick-place
    toss: pick-place
    lay: pick-place
    stick: pick-place
    return: pick-place
    position: pick-place
    deposit: pick-place
    # Levin's (1993) put verbs (9.1) not above, and her herd verbs (47.5.2) that say objects are brought together.
    arrange: pick-place
    insert: pick-place
    immerse: pick-place
    implant: pick-place
    sling: pick-place
    install: pick-place
    mount: pick-place
    situate: pick-place
    stash: pick-place
    stow: pick-place
    lodge: pick-place
    gather: pick-place
    collect: pick-place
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
  # The attribute FoA's colours (paper III-B-1) are those select measures (stages/select/measure.py COLOR_LABELS:
  # six hues, black and white), so that every colour said can match a detection.
  # Multi-word object names kept whole, though a tagger would split them ("can" as a verb).
  names: [chips can, potted meat can, cracker box, gelatin box, sugar box, pudding box, bleach cleanser,
          mustard bottle, tomato soup can, tuna fish can, master chef can, coffee can, spray bottle,
          soap bar, remote control, credit card, cell phone, alarm clock, butter knife, wine bottle,
          tissue box, key chain, baseball bat, tennis racket, teddy bear, hair drier, potted plant,
          cutting board, soap bottle, paper towel, toilet paper, dish sponge, salt shaker, pepper shaker]
  quantity_nouns: [set, piece, slice, bunch, pair, couple, handful, bit, chunk, bar, pack, packet, loaf, bag, stack, pile, lot, wedge, cluster, head, section, half, roll]  # (list) "two sets of keys" targets the keys
  part_nouns: [door, handle, lid, cap, knob, top]     # (list) "the door of the fridge" targets the fridge
  motion_nouns: [step, stride, pace, left, right, u-turn]  # (list) the object of a way of moving ("take two steps", "hang a right") is no target
  fillers: [um, uh, er, erm, hmm, uhm, mm]            # (list) dropped before parsing

select:
  # What detections.npz depends on: the detector and how each detection is measured (its cache is keyed on this alone).
  measure:
    detector: auto               # (str) auto | recorded | ssd-coco | onnx; auto takes the recording's /detections, else ssd-coco
    min_score: 0.1               # (float) detections scoring less are not kept at all; select.foa counts only what is kept, so keep it at or below select.foa.weak_score
    voxel_size_m: 0.15           # (float) voxel edge (paper III-B-2); index = floor(position / size) in the environment frame
    detection_tolerance_s: 0.05  # (float) a recorded detection belongs to the colour frame nearest in stamp, within this
    depth_band_m: 0.06           # (float) object points lie within this of the object's depth, or of half its size when larger
    min_points: 12               # (int) a detection with fewer valid depth points has no 3D position
    large_object_m: 1.0          # (float) a box this wide (m) or more may cut its object: a colour commoner inside than in the ring is the object's
    # A large object's box holds what it stands beside: a fridge's holds half the table top. Where up is known, a
    # horizontal slab (support_band_m either side of its height) holding this share of a large box's points is a
    # support surface (a table top, the floor), not the object, whose faces are vertical; its points are left out. 0: kept.
    support_share: 0.2           # (float)
    support_band_m: 0.02         # (float)
    body_radius_m: 0.08          # (float) depth points this near the demonstrator's bones are the demonstrator, not the object
    background_ring_px: 6        # (int) width of the ring around a box whose colour is taken as the background's
    color_min_saturation: 0.25   # (float) HSV saturation below which a pixel votes black, white or none, not a hue
    color_black_value: 0.22      # (float) HSV value below which a pixel votes black
    color_white_value: 0.70      # (float) HSV value above which an unsaturated pixel votes white
    points_for: target           # (str) target: only the classes the instruction's target may be (its name's, synonyms' and confusions') get their colour and 3D points; the others their box alone (the FoA saves the measuring too; detections.npz says which). all: every detection (foa eval: the no-FoA baseline needs them)
    # The FoA saves the detector's time: a network detector (ssd-coco, onnx) looks at a frame where a hand is near an
    # object it found, and elsewhere only now and then; recorded detections are read in every frame. detections.npz's
    # frame_stamp_ns lists the frames looked at, and the existence probability is smoothed over them in time.
    # Another object inside a box is not the box's object: a cup before a microwave, a bottle on a table. Pixels of
    # another detection (another class, scoring at least min_score) lying inside this box are left out of its colour
    # and 3D, when that one's area is at most this share of this one's; 0: none left out.
    inner_share: 0.5             # (float)
    # Another object in front of a box places its depth band wrong: a bottle set before a bowl covers the bowl's
    # middle, and the band (seeded there) was the bottle's, its points and colour too. Another detection overlapping
    # this box, of another class and at most this many times its area, whose pixels inside it are nearer by more
    # than depth_band_m than this box's other pixels, is in front: the band is seeded on the pixels it leaves.
    # Larger boxes are left alone (a table's runs under a cup toward the camera, nearer where it covers it). 0: none.
    occluder_area: 4.0           # (float)
    # ... and overlapping it by less than this (intersection over union): a box that much the same is the same
    # object under another class (COCO's SSD boxes an orange as a sports ball too), nearer than what is beside it.
    occluder_max_iou: 0.5        # (float)
    # In the image plane (no depth) the cells a detection occupies: sides, its silhouette's leftmost and rightmost
    # cells in each row of cells (an opened door's pixels still cover where the door was, the body is there, not behind
    # it; the silhouette's free side moves away from the handle); points, every cell its pixels cover.
    plane_cells: sides           # (str) sides | points
    look:
      every_s: 2.0                # (float) a frame at least this often, wherever the hands are; 0: every frame
      near_scale: 2.0             # (float) and every frame where a hand tip's pixel lies in a box of the last frame looked at, the box scaled by this about its centre
      near_score: 0.3             # (float) boxes scoring at least this count for that (of the classes the target may be, with points_for: target; never a person's)
      coarse_share: 0.25          # (float) near a box this large a share of the frame's width or height the coarse passes run too; near a smaller one the native pass alone
      linger_s: 1.0               # (float) and it goes on looking so for this long after the hand was last near: the existence after a release is seen where the hand left it
      remember_s: 2.0             # (float) the boxes of every frame looked at within this long count for "near", not the last frame's alone: a detector's score flickers, and one look without the target's box left the hand unwatched until the next every_s (a grasp missed)
    ssd:                          # the built-in SSD-MobileNetV2 (COCO) through OpenCV's DNN module
      input_width: 960            # (int) network input, 16:9. At 534x300 it found no cup, apple or orange in a 960x540 scene where 960x540 finds all three in every frame, at about the cost of 534x300 plus two hand crops
      input_height: 540           # (int)
      # More whole-frame passes at smaller inputs, for objects too large for the native pass: a fridge a metre or
      # two away fills half the frame. On the drawn fridge's recordings, 534x300 called it a refrigerator at
      # 0.85-0.98 (median) with the door closed, and 300x300 was the one that still did once it was open (median
      # 0.27-0.74 in 7 of 8); 960x540 never above 0.24. They cost about half of the first pass. [] turns them off.
      coarse_inputs: [[534, 300], [300, 300]]   # (list) [width, height] each
      hand_crops: false           # (bool) also run on native-resolution crops around the projected hand tips, and merge
      crop_px: 300                # (int) side of a hand crop, colour pixels
      nms_iou: 0.5                # (float) boxes of one class overlapping more than this are merged
      threads: 2                  # (int) OpenCV threads
    onnx:                         # a user's own detector exported to ONNX (YOLOv5/YOLOv8 output layout)
      model: ""                   # (str) path to the .onnx file
      classes: []                 # (list) class names in output order
      input_size: 640             # (int) square network input
      layout: yolov8              # (str) yolov8 (1 x (4+C) x N) or yolov5 (1 x N x (5+C))
  # Which measured detections are the target: the target-name and attribute FoA (paper III-B-2).
  foa:
    min_score: 0.3               # (float) detections scoring less are ignored, except the target's weak ones below
    # Hysteresis over the target's detections (as ByteTrack keeps low-score boxes that continue a track):
    # a target-class detection scoring from weak_score up to min_score counts when it lies within weak_radius_m
    # of a counted target detection at most weak_gap_s away in time, chained forwards and backwards.
    # A detector's score flickers on an object it sees every frame; this keeps the object where it was seen.
    weak_score: 0.1              # (float) min_score here and confusions: {} count confident detections only
    weak_radius_m: 0.1           # (float)
    weak_radius_extent: 0.25     # (float) or this share of the object's extent (m) when larger: a fridge's mean moves as its door swings
    weak_gap_s: 1.0              # (float)
    # The target name matches the detector's classes through these (name or head noun -> class).
    synonyms: {mug: cup, coffee mug: cup, tea cup: cup, teacup: cup, glass: cup, coffee cup: cup, paper cup: cup,
               fridge: refrigerator, water bottle: bottle, wine bottle: bottle, spray bottle: bottle,
               mustard bottle: bottle, television: tv, phone: cell phone, remote control: remote, sofa: couch,
               table: dining table, plant: potted plant, microwave oven: microwave, doughnut: donut,
               can: bottle, tin: bottle}  # COCO has no can: the SSD calls one a bottle, or a cup (below); "soda can" by its head noun
    # Classes a detector mistakes the target's class for (COCO SSD calls the photographed apple a sports ball, a kite or a mouse):
    # their detections count as the target only by the hysteresis above, never on their own.
    confusions: {apple: [sports ball, kite, orange, donut, mouse], orange: [sports ball, apple], cup: [vase, wine glass],
                 bottle: [vase], can: [vase], tin: [vase]}  # (keyed by a class, or by the target's own name)
    # An object the detector has no class for, named by a synonym: more classes that stand for it as that one does
    # (confident detections of them are the target's own). COCO's SSD calls a can a bottle at 0.2-0.4 before it is
    # moved and a cup at 0.4-0.55 after (the real video). A real cup in view is then taken for the can too.
    stand_ins: {can: [cup], tin: [cup]}  # (keyed by the target's name or its head noun)

  # The target's round shape (select.json's centres, detect's contact): a vertical cylinder (a circle fitted to the
  # depth points in a slice at the hand's height, or the object's middle) or a sphere, fitted by RANSAC, the one
  # whose inliers lie nearer it kept. Cups, bottles and bowls are cylinders, fruit spheres.
  shape:
    slice_half_m: 0.02         # (float) the cylinder's circle: the depth points this far above and below the slice's height
    slice_top_m: 0.01          # (float) the object's top this deep is left out of the slice (a rim or lid seen from above)
    min_points: 20             # (int) points a shape needs to be fitted
    max_radius_m: 0.15         # (float) a shape is round if it is at most this wide (what one hand grasps), its points seen at most twice this across (a microwave's front, its handle's bump fitting a small circle, is not) ...
    max_ratio: 1.6             # (float) ... and at most this many times the half-width of the points on it (a flat face fits a far wider one)
    tolerance_m: 0.004         # (float) a point lies on a shape within this (a depth camera's noise at 1-2 m; a detector's box holds more than its object)
    iterations: 200            # (int) RANSAC samples tried per shape (drawn with a fixed seed: the same points give the same shape)
    min_inliers: 0.4           # (float) a shape is kept only if this share of the points lie on it

detect:
  max_hand_distance_m: 0.2     # (float) Eq. 1 candidates farther than this from the hand tip are ignored (paper III-B-3)
  existence_threshold: 0.5     # (float) existence probability criterion for grasp and release (paper III-B-3)
  window_fraction: 0.1         # (float) existence probability smoothing window, fraction of the demonstration (paper Fig. 4)
  window_max_s: 2.0            # (float) the window is at most this long, so a long recording does not blur a short manipulation away
  existence_frames: detected   # (str) detected | all: the frames the existence probability is measured over: those in which the target was detected somewhere (a frame that missed it, or in which a hand hid it, says nothing of where it is), or every frame looked at (the paper's)
  hidden_hand_s: 0.5          # (float) with existence_frames: detected, a target that first appears or last vanishes with no hand tip within max_hand_distance_m of it (known within this of the sighting) was there unseen: the frames before (after) say nothing; else it was brought into (carried out of) view and is not there. 0: always not there
  min_detections: 2            # (int) a voxel needs more than one target detection (paper III-B-3)
  location: points             # (str) points: voxels occupied by the target's points; centroid: the voxel of each detection's mean (the paper)
  min_voxel_points: 8          # (int) points of one detection that make a voxel occupied (location: points)
  # Places: the existence is also measured where the target's centre stood, free of the voxel grid. A short move
  # (less than a voxel, or along the camera's line of sight, where the depth points are the object's front alone)
  # can leave it in the same voxels before and after, and no voxel has its grasp or release.
  places: true                 # (bool) measure it at places too; false: voxels alone
  place_radius_m: 0.075        # (float) a place holds the detections whose centre lies within this of its median (half a voxel)
  place_max_extent_m: 0.3      # (float) detections wider than this (m) have no place: a door's centre moves as it swings
  # Eq. 1's T_i: closest, the one closest approach of the whole recording (the paper); every, each visit's closest approach
  # (each run of samples within max_hand_distance_m: in several steps the hand comes back to a place, and in one a hand
  # that moves a distractor beside the target passes nearer the target than when it takes it); auto: every when the
  # instruction has several steps, closest with one
  visits: every                # (str) every | closest | auto
  # The existence's change at a candidate (its credibility's last factor), over one smoothing window each side:
  # dwell: either side of the hand's hold; visit: on the side where the object is away (after a grasp, before a
  # release) from where the hand left (or came into) Eq. 1's distance of the place: an object lifted slowly stays in
  # its voxel after the hold, and in a plain video a door's silhouette settles before the hand lets go
  change_across: visit          # (str) visit | dwell
  visit_rise_m: 0.015          # (float) visits: every: within one run of samples, every closest approach that the hand drew back from by more than this before it came close again (0: the run's one); about 3.5 times a real Kinect's still hand-tip jitter (sd 4.1 mm an axis), so jitter does not split a dwell
  # Contact (the grasp is the first moment the hand touches the target, the release the last; see the README):
  # surface: where the hand tip crossed the target's surface, when the target is round at the hand's height (a
  # vertical cylinder or a sphere fitted to its depth points: cups, bottles, fruit) and the tip rests inside it; where the approach
  # ended (the departure began, for the release), when it rests on or outside it. Where the target is not round
  # (a door's handle), the fingertip meets it somewhere between two moments the recording shows: where the tip first
  # comes within closure_m of the distance to the surface (its depth points, the back mirrored) at which it then
  # holds it, and where the approach ends; the middle of the two is taken (detect.json's "window" gives both).
  # window: always the middle; stillness: always the approach's end.
  contact: surface             # (str) surface | window | stillness
  surface_ray_m: 0.015         # (float) surface points this near the camera's line of sight through the tip say whether it is inside
  # Where the tip rests inside a round target, how much of that depth is the fingers' closing travel past first touch
  # and how much the tracker's hand tip sitting off the fingertip, the recording cannot tell. Contact begins where the
  # tip was this share of its resting depth inside (0: where it crossed the surface itself; 0.3 and 0.5 took the
  # at-rest hands' grasps nearer and the decelerating ones' farther, and the median error up: see the README).
  surface_depth_share: 0.0     # (float)
  surface_window_s: 1.5        # (float) the crossing is looked for this far from the hold
  hold_s: 0.15                 # (float) the hold: this far either side of the stillest moment near Eq. 1's T_i
  closure_m: 0.015             # (float) how much farther from the surface than in the hold the fingertip is when it first touches (the fingers' closing travel)
  noise_k: 2.5                 # (float) or this many times the hold's jitter (robust), when larger
  closure_max_s: 0.3           # (float) the window is at most this long: the fingers close (or open) within it; a surface crossing farther from the approach's end is cut to it
  window_at: 0.5               # (float) where in the window the moment is taken: 0 its surface end (the tip within closure_m), 1 the approach's end
  travel_fallback: true        # (bool) where the surface never shows the tip leaving (it stays on a door's pixels in the image plane), the window's other end is where the hand itself has moved closure_m (false: the approach's end alone)
  # The dwell's margin: above what a still hand tip strays in a real tracker (the Kinect v2 skeletons of
  # shared/fixtures/real: 27 mm from its median within 0.6 s, 99th percentile of 27 still windows), so that one
  # hold is not cut in two. At 0.03 a hold whose joint the tracker only inferred for a while was cut, and the
  # release found where the object came to rest, 0.2-0.6 s early (at 0.04, 5 more of the 1,200 steps of
  # make eval-steps SEED=0 and 1 had their release within 0.2 s; our synthesizer's data).
  # A candidate whose hand moved more than this across its stillest moment (still_by) never held there: no credibility.
  contact_margin_m: 0.04       # (float) the hand's dwell lasts while it stays within this of its position at the closest approach ...
  dwell_gap_s: 0.2             # (float) ... across excursions at most this long (a tracker's inferred joint drifts off and back; a departure does not return); so does a tip's stay inside a round target's surface (contact: surface)
  onset: min-jerk              # (str) min-jerk: the approach ends where a minimum-jerk fit of its deceleration ends (and the departure begins where its fit begins); margin: the ends of the dwell
  smooth_samples: 3            # (int) median filter over hand-object distance samples
  # The hand's dwell and the approach's end (onset: min-jerk):
  speed_tol_mps: 0.05          # (float) speed jitter tolerated while walking back from the dwell to the approach's peak speed (m/s; above the tracker's moving jitter, 6-9 mm a sample)
  speed_smooth_s: 0.15         # (float) the speed is averaged over this for the walk: one jittery sample of a real tracker would end it
  max_reach_s: 2.0             # (float) the deceleration fitted is at most this long (a reach lasts about 1 s)
  still_search_s: 1.0          # (float) the dwell is the stillest moment within this of Eq. 1's closest approach (a carried object's centre can pass the voxel's mid-reach)
  still_half_s: 0.15           # (float) stillness is measured over this either side of a sample (still_by)
  still_by: displacement       # (str) how still the hand is at a sample: displacement, how far the median of the tip over the next still_half_s lies from the median over the last (a tracker's jitter averages out); spread, the tips' median distance from their median over both (a jitter of 2 cm, as a hand 8 px long in a video has, hides the hold)
  dwell_seed_s: 0.1            # (float) the dwell's centre is first taken over this either side of the stillest moment
  # The departure is measured from where the hand left (the median of the dwell's last dwell_end_s), the approach to the
  # dwell's middle: a real tracker's hand tip shifts by a few cm within a hold (an inferred joint drifts off), and
  # measured from the middle that shift looks like the departure begun (the release found at the object's arrival,
  # 0.2-0.4 s early). The dwell's first samples are the approach's last centimetres, and measured to them the approach
  # ended early. 0: the departure from the middle too.
  dwell_end_s: 0.15            # (float)
  # ... and where the hand left is where it was just before the departure began: the departure is fitted again from
  # the dwell_end_s before the start first found (a withdrawal that starts slowly stays within contact_margin_m for
  # 0.2-0.3 s, and the dwell's last samples are on the way already). Once: a second time, a constant-speed departure's
  # start (an abrupt profile) fitted from its own first sample went 0.37 s back (tests/test_detect.py).
  departure_refits: 1          # (int) 0: fitted once only, from the dwell's end
  # Choosing among candidates:
  credible_dwell_s: 0.3        # (float) a candidate whose hand dwelt less than this is discounted in proportion: a passing hand closes on nothing
  strong_share: 0.6            # (float) of candidates sharing a dwell, those with this share of the best credibility compete on distance
  pair_overlap_s: 0.1          # (float) a release's dwell may begin this much before its grasp's ends (tracker jitter at the dwell's ends)
  # When each step was said (its own message's log time, where the transcript came as several): a soft prior on the
  # joint assignment of several steps, never a window. A pair's evidence is weighed by 1 - said_prior (1 - exp(-(d /
  # said_scale_s)^2)), d its grasp's distance from the moment its step was said. 0: not used.
  said_prior: 0.0              # (float)
  said_scale_s: 3.0            # (float)

encode:
  waypoint_spacing_m: 0.05     # (float) the pick-place trajectory is discretized to waypoints this far apart
