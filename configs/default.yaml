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
