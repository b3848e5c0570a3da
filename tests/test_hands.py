"""Hands from the images: MediaPipe on a real video, the demonstrator's side, and the lift to 3D with the depth."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from foa_cli.detectors.hands import (
    KINECT_JOINTS,
    LANDMARKS,
    Hand,
    agrees,
    demonstrator_side,
    hand_pixels,
    lift,
    lift_joints,
    pose_pixels,
    upright,
)
from tests.conftest import SHARED, needs_shared

VIDEO = SHARED / "fixtures" / "real" / "video" / "can-to-tray.mp4"
K = np.array([[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]])
D = np.zeros(8)


def test_the_label_is_the_demonstrators_own_hand_for_a_camera_facing_them() -> None:
    # MediaPipe labels as if the image were mirrored: its "Left" on a camera facing the demonstrator is their right.
    assert demonstrator_side("Left") == "right" and demonstrator_side("Right") == "left"
    assert demonstrator_side("Left", mirrored=True) == "left"


def test_a_fingertip_on_an_object_keeps_the_fingers_depth() -> None:
    """A hand at 0.50 m over an object at 0.62 m: a landmark on the finger's edge is lifted to the finger, not the object."""
    depth = np.full((480, 640), 0.62, np.float32)
    depth[:, :300] = 0.50  # the hand covers the image's left part
    depth[100:110, 100:110] = 0.0  # and a hole without depth
    pts = lift(np.array([[299.0, 240.0], [200.0, 100.0], [98.0, 105.0], [500.0, 240.0], [np.nan, 1.0], [105.0, 105.0]]),
               depth, K, D)
    assert pts[0, 2] == pytest.approx(0.50, abs=1e-6)  # on the edge: the window holds both, the nearest surface wins
    assert pts[1] == pytest.approx([(200 - 320) / 600 * 0.5, (100 - 240) / 600 * 0.5, 0.5], abs=1e-6)
    assert pts[2, 2] == pytest.approx(0.50, abs=1e-6)  # the hole's rim
    assert pts[3, 2] == pytest.approx(0.62, abs=1e-6)
    assert np.isnan(pts[4]).all() and np.isnan(pts[5]).all()  # no pixel; inside the hole, no depth


def test_landmarks_become_the_drivers_joints_of_that_side() -> None:
    pixels = np.tile([[320.0, 240.0]], (21, 1))
    pixels[LANDMARKS["handtip"]] = [380.0, 240.0]
    depth = np.full((480, 640), 0.8, np.float32)
    for side in ("left", "right"):
        joints = lift_joints(hand_pixels(Hand(side, 0.9, pixels)), depth, K, D)
        assert set(joints) == set(KINECT_JOINTS[side].values())
        tip = joints[KINECT_JOINTS[side]["handtip"]]
        assert tip == pytest.approx([0.08, 0.0, 0.8], abs=1e-6)


@needs_shared
def test_mediapipe_finds_the_demonstrators_right_hand_in_the_real_video() -> None:
    """The person in the video reaches with the right hand; it is found, and called right, in at least 90% of the
    frames where a hand is found at all (the hand is in view throughout)."""
    import av

    from foa_cli.detectors.hands import MediaPipeHands

    finder = MediaPipeHands()
    seen = right = 0
    with av.open(str(VIDEO)) as video:
        for frame in video.decode(video=0):
            hands = finder.find(frame.to_ndarray(format="rgb24"))
            seen += bool(hands)
            right += any(h.side == "right" for h in hands)
    finder.close()
    assert seen >= 140  # of 149 frames
    assert right / seen >= 0.9


ASTRONAUT = Path(__file__).parent / "data" / "astronaut.jpg"


def _pose(nose: tuple[float, float], left: tuple[float, float], right: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    landmarks = np.full((33, 2), 100.0)
    landmarks[0], landmarks[11], landmarks[12] = nose, left, right
    return landmarks, np.ones(33)


def test_a_body_with_its_nose_below_its_shoulders_is_made_up() -> None:
    """With the head out of view Pose makes up a body on the shirt; a nose below the shoulders gives it away."""
    assert upright(*_pose((300, 100), (350, 200), (250, 200)))
    assert not upright(*_pose((300, 250), (350, 200), (250, 200)))
    landmarks, vis = _pose((300, 100), (350, 200), (250, 200))
    vis[0] = 0.2
    assert not upright(landmarks, vis) and pose_pixels(landmarks, vis) == {}


def test_the_pose_body_is_taken_only_where_its_wrist_is_the_hands() -> None:
    landmarks, vis = _pose((300, 100), (350, 200), (250, 200))
    landmarks[16] = (200, 300)  # Pose's right wrist
    body = pose_pixels(landmarks, vis)
    assert body[12] == pytest.approx([250, 200]) and body[3] == pytest.approx([300, 200])  # right shoulder; the neck
    assert body[11] == pytest.approx([250 + 100 / 3, 200])  # the right clavicle, between the shoulder and the neck
    hand = np.tile([[205.0, 305.0]], (21, 1))
    hand[LANDMARKS["hand"]] = [205.0, 345.0]  # a hand 80 px long
    assert agrees(body, [Hand("right", 0.9, hand)])
    hand += [150.0, 0.0]  # the same hand 150 px to the right: Pose's wrist is not its wrist
    assert not agrees(body, [Hand("right", 0.9, hand)])


def test_pose_finds_a_real_persons_shoulders_on_their_own_sides() -> None:
    """A real photograph (NASA, public domain, as scikit-image ships it): the person faces the camera, so their right
    shoulder is on the image's left."""
    import cv2

    from foa_cli.detectors.hands import MediaPipePose

    finder = MediaPipePose()
    landmarks, vis = finder.find(np.ascontiguousarray(cv2.imread(str(ASTRONAUT))[..., ::-1]))
    finder.close()
    assert upright(landmarks, vis)
    body = pose_pixels(landmarks, vis)
    assert body[12][0] < body[3][0] < body[5][0]  # right shoulder, neck, left shoulder, from the image's left
    assert body[27][1] < body[3][1]  # the nose above the neck


@needs_shared
def test_no_body_is_taken_where_the_head_is_out_of_view() -> None:
    """The real video frames the torso and the table: Pose's bodies there are made up, and none is taken, while the
    hands still are."""
    import av

    from foa_cli.config import load_config
    from foa_cli.detectors.hands import BodyFinder

    finder = BodyFinder(load_config().recording)
    tips = 0
    with av.open(str(VIDEO)) as video:
        for frame in video.decode(video=0):
            tips += KINECT_JOINTS["right"]["handtip"] in finder.pixels(frame.to_ndarray(format="rgb24"))
    finder.close()
    assert finder.pose_taken == 0 and tips >= 130
