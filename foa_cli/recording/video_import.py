"""``foa import VIDEO``: a plain video (any container and codec PyAV reads) as an image-plane recording.

A video has no depth and no calibration, so the recording is in the image
plane (frame ``image_plane``, in pixels; README: the image-plane mode):
- /rgb/image_raw/compressed: each frame as JPEG (an MJPEG video's frames as they are);
- /rgb/camera_info: the image's size, its K all zero (ROS's uncalibrated camera), frame ``image_plane``;
- /body_tracking_data: the joints MediaPipe finds (recording.hands_*: the hands, and Pose's body where it is
  believable) at their pixels (x = u, y = v, z = 0), as the Azure Kinect driver's markers (body id 1);
- /transcript with --text.

Stamps are the frames' presentation times (ns from the video's start).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import cv2
import numpy as np

from foa_cli.config import RecordingConfig, load_config
from foa_cli.errors import RecordingError
from foa_cli.recording.types import IMAGE_PLANE
from foa_cli.recording.writer import atomic_recording, header, joint_marker, uncalibrated_camera_info

K4A_TRACKS = ("COLOR", "DEPTH", "IR", "IMU")


def is_k4a(path: Path) -> bool:
    """Whether ``path`` is an Azure Kinect recording (Matroska with the recorder's tracks) rather than a plain video.
    A file PyAV cannot open is left to the Matroska reader when it is named .mkv (which says why in one line)."""
    import av

    try:
        with av.open(str(path)) as container:
            titled = {s.metadata.get("title") for s in container.streams}
            return "matroska" in container.format.name and bool(titled & set(K4A_TRACKS))
    except FileNotFoundError:
        raise RecordingError(f"{path}: no such file") from None
    except (av.error.FFmpegError, OSError) as err:
        if path.suffix.lower() == ".mkv":
            return True
        raise RecordingError(f"{path}: not a video PyAV can read ({err}); give a video or an Azure Kinect recording (.mkv)") from err


def import_video(src: Path, dst: Path, text: Optional[str] = None, hands: str = "mediapipe",
                 cfg: Optional[RecordingConfig] = None) -> dict[str, int]:
    """Write ``dst`` (MCAP, image plane) from the video ``src``; the number of messages per topic.

    ``dst`` appears whole or not at all: the file is written beside it and renamed.
    """
    import av

    if hands not in ("none", "mediapipe"):
        raise RecordingError(f"{src}: unknown --hands {hands!r}; use mediapipe or none")
    settings = cfg or load_config().recording
    try:
        container = av.open(str(src))
    except FileNotFoundError:
        raise RecordingError(f"{src}: no such file") from None
    except (av.error.FFmpegError, OSError) as err:
        raise RecordingError(f"{src}: not a video PyAV can read ({err}); give a video file") from err
    if not container.streams.video:
        container.close()
        raise RecordingError(f"{src}: no video stream (a {container.format.name} file); give a video")
    from foa_cli.detectors.hands import BodyFinder

    finder = BodyFinder(settings) if hands == "mediapipe" else None
    try:
        with container, atomic_recording(dst) as out:
            _frames(container, out.put, finder, text)
            if not out.counts.get("/rgb/image_raw/compressed"):
                raise RecordingError(f"{src}: no frame could be decoded; the video is empty or damaged")
    except av.error.FFmpegError as err:
        raise RecordingError(f"{src}: damaged, it cannot be read past a point ({err}); encode it again") from err
    finally:
        if finder is not None:
            finder.close()
    counts = out.counts
    if finder is not None:
        counts["hands: none found"] = counts["/rgb/image_raw/compressed"] - counts.get("/body_tracking_data", 0)
    return counts


def _frames(container: Any, put: Any, finder: Any, text: Optional[str]) -> None:
    stream = container.streams.video[0]
    stream.thread_type = "AUTO"
    mjpeg = stream.codec_context.name in ("mjpeg", "jpeg")
    base: Optional[int] = None
    last = -1
    for packet in container.demux(stream):
        raw = bytes(packet) if mjpeg else b""
        for frame in packet.decode():
            pts = frame.pts if frame.pts is not None else packet.dts
            stamp_s = float(pts * frame.time_base) if pts is not None and frame.time_base is not None else 0.0
            stamp = int(round(stamp_s * 1e9))
            base = stamp if base is None else base
            stamp = max(stamp - base, last + 1)  # strictly increasing, from 0
            last = stamp
            rgb = frame.to_ndarray(format="rgb24")
            if stamp == 0:
                h, w = rgb.shape[:2]
                put("/rgb/camera_info", "sensor_msgs/CameraInfo", uncalibrated_camera_info(w, h, stamp), stamp)
                if text:
                    put("/transcript", "std_msgs/String", {"data": text}, stamp)
            data = raw if raw else cv2.imencode(".jpg", np.ascontiguousarray(rgb[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, 92])[1].tobytes()
            put("/rgb/image_raw/compressed", "sensor_msgs/CompressedImage",
                {"header": header(stamp, IMAGE_PLANE), "format": "jpeg", "data": data}, stamp)
            if finder is not None:
                joints = finder.pixels(rgb)
                if finder.found_hand(joints):  # a hand tip: Pose's body alone is no hand
                    markers = [joint_marker(stamp, 100 + j, (float(p[0]), float(p[1]), 0.0), IMAGE_PLANE)
                               for j, p in sorted(joints.items())]
                    put("/body_tracking_data", "visualization_msgs/MarkerArray", {"markers": markers}, stamp)
