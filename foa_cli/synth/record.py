"""Write a scripted demonstration as an Azure Kinect ROS 2 recording.

Topics and frames are those of the Azure Kinect ROS driver and its body
tracker: images in rgb_camera_link, the skeleton in depth_camera_link (a few
centimetres and six degrees apart), both hung under camera_base on
/tf_static, and the robot's head pose world -> camera_base on /tf.
"""

from __future__ import annotations

import dataclasses
import heapq
import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from foa_cli.geometry import Array, apply, invert, make_transform, matrix_to_quat, rotation_about
from foa_cli.recording.types import IMAGE_PLANE
from foa_cli.recording.writer import (
    BASE_R_OPTICAL,
    RecordingWriter,
    camera_info,
    header,
    image,
    joint_marker,
    transform_stamped,
    uncalibrated_camera_info,
)
from foa_cli.synth import demo as demo_mod
from foa_cli.synth import fronts, tracker
from foa_cli.synth.render import Buffers, Camera, Primitive, draw, empty_buffers, shade
from foa_cli.synth.scene import COLOURS_BGR

BASE_NS = 1_760_000_000_000_000_000
PERSON_ID, BYSTANDER_ID, TABLE_ID = 90, 91, 99
FALSE_POSITIVE_CLASSES = ("dining table", "cup", "bowl", "bottle", "book", "cell phone", "kite", "sports ball")


@dataclass(frozen=True)
class SynthOptions:
    """How a demonstration is recorded."""

    width: int = 640
    height: int = 360
    rate_hz: float = 5.0
    skeleton_hz: float = 0.0  # 0: 15 or 30 Hz, drawn per recording (the Azure Kinect body tracker runs at up to 30)
    colour_format: str = "raw"  # raw (bgra8 Image) or jpeg (CompressedImage)
    detections: bool = True
    transcript: bool = True
    photos: bool = False  # cups, apples and oranges from real photographs, camera nearer the table
    duration: float = 0.0  # seconds; a longer recording goes on with idle gestures after the task
    no_depth: bool = False  # a plain video's layout: no depth, no TF, the joints in pixels (frame image_plane)
    steps: int = 1  # manipulations said and shown: the scenario's, then pick-places of other objects


# The head camera's views: position, pitch down and yaw (degrees).
VIEWS = {
    "table": ((0.0, 0.0, 1.5), 38.0, 0.0),
    # nearer above the table, so that objects stand 80 to 150 px tall at 960x540, as a COCO detector needs
    "near": ((0.45, 0.0, 1.32), 52.0, 0.0),
    # turned toward the drawn fridge beside the table, which then fills half the frame's height
    "fridge": ((0.0, 0.0, 1.5), 13.0, -28.0),
}


def view_of(scenario: str, photos: bool) -> str:
    """The view a recording is made from."""
    if not photos:
        return "table"
    return "near" if scenario == "pick-place" else "fridge"


def rig(width: int, height: int, view: str = "table") -> dict[str, Array]:
    """Camera poses and intrinsics: world_T_base, base_T_rgb, base_T_depth, K, D."""
    position, pitch, yaw = VIEWS[view]
    turn = rotation_about(np.array([0, 0, 1.0]), np.deg2rad(yaw)) @ rotation_about(np.array([0, 1.0, 0]), np.deg2rad(pitch))
    world_T_base = make_transform(np.array(position), matrix_to_quat(turn))
    base_T_rgb = make_transform(np.array([0.0, -0.032, 0.001]), matrix_to_quat(BASE_R_OPTICAL))
    tilt = rotation_about(np.array([1.0, 0, 0]), np.deg2rad(-6.0))
    base_T_depth = make_transform(np.array([0.0, 0.0, 0.0]), matrix_to_quat(BASE_R_OPTICAL @ tilt))
    f = 0.47 * width
    k = np.array([[f, 0, width / 2 + 1.3], [0, f, height / 2 - 2.1], [0, 0, 1]])
    d = np.array([0.08, -0.04, 0.0004, -0.0003, 0.005, 0.0, 0.0, 0.0])
    return {"world_T_base": world_T_base, "base_T_rgb": base_T_rgb, "base_T_depth": base_T_depth, "k": k, "d": d}


def static_scene(d: demo_mod.Demo) -> list[Primitive]:
    prims = [
        Primitive("plane", np.array([0, 0, 0.0]), np.array([0, 0, 1.0]), np.array([70, 80, 90.0])),
        Primitive("plane", np.array([3.2, 0, 0]), np.array([-1.0, 0, 0]), np.array(d.wall, dtype=np.float64)),
        Primitive("box", np.array([0.95, 0, demo_mod.TABLE_Z - 0.02]), np.array([0.42, 0.75, 0.02]),
                  np.array([70, 120, 165.0]), TABLE_ID),
    ]
    for obj in d.objects:
        if not d.moved(obj):
            prims.append(_object_prim(obj, obj.centre))
    if d.appliance is not None:
        a = d.appliance
        inside = fronts.inside(2 * a.half[0], 2 * a.half[2]) if a.drawn else None
        prims.append(Primitive("box", a.centre, a.half, np.array([225, 225, 220.0]), a.ident, a.rot if a.yaw else None, inside))
    return prims


def _object_prim(obj: demo_mod.SceneObject, centre: Array) -> Primitive:
    if obj.shape == "sphere":
        return Primitive("sphere", centre, np.array(obj.size), obj.albedo, obj.ident)
    return Primitive("cylinder", centre - np.array([0, 0, obj.size[1] / 2]), np.array(obj.size), obj.albedo, obj.ident)


def _person_prims(joints: Array, shirt: tuple[int, int, int], ident: int) -> list[Primitive]:
    skin, cloth = np.array(demo_mod.SKIN, float), np.array(shirt, float)
    torso_c = (joints[0] + joints[3]) / 2
    prims = [Primitive("box", torso_c, np.array([0.1, 0.17, np.linalg.norm(joints[3] - joints[0]) / 2]), cloth, ident),
             Primitive("sphere", joints[26], np.array([0.1]), skin, ident)]
    for sh, el, wr, hd, tip in ((5, 6, 7, 8, 9), (12, 13, 14, 15, 16)):
        for a, b, r, col in ((sh, el, 0.05, cloth), (el, wr, 0.04, skin)):
            for s in np.linspace(0, 1, 5):
                prims.append(Primitive("sphere", joints[a] + s * (joints[b] - joints[a]), np.array([r]), col, ident))
        prims.append(Primitive("sphere", joints[hd], np.array([0.042]), skin, ident))
        prims.append(Primitive("sphere", (joints[hd] + joints[tip]) / 2, np.array([0.03]), skin, ident))
    return prims


def _bystander_joints(at: Array, t: float) -> Array:
    tips = {"left": at + np.array([-0.1, -0.3, 0.85 + 0.05 * np.sin(t)]), "right": at + np.array([-0.1, 0.3, 0.85])}
    return demo_mod.body_joints(at, tips)


def _detections(d: demo_mod.Demo, buf: Buffers, rng: np.random.Generator, stamp: int) -> dict[str, Any]:
    classes = {o.ident: o.class_id for o in d.objects}
    if d.appliance is not None:
        classes[d.appliance.ident] = d.appliance.class_id
    classes[PERSON_ID] = "person"
    dets = []
    for ident, klass in classes.items():
        ys, xs = np.nonzero(buf.ident == ident)
        if len(xs) < 60 or rng.random() < 0.05:  # too occluded to detect, or simply missed
            continue
        x0, x1, y0, y1 = xs.min(), xs.max() + 1, ys.min(), ys.max() + 1
        w, h = (x1 - x0) * rng.uniform(0.94, 1.06), (y1 - y0) * rng.uniform(0.94, 1.06)
        cx, cy = (x0 + x1) / 2 + rng.normal(0, 0.02 * w), (y0 + y1) / 2 + rng.normal(0, 0.02 * h)
        dets.append(_det(stamp, klass, float(np.clip(rng.beta(8, 2), 0.3, 0.99)), cx, cy, w, h))
    for _ in range(int(rng.poisson(0.4))):
        w, h = rng.uniform(20, 120, 2)
        dets.append(_det(stamp, str(rng.choice(FALSE_POSITIVE_CLASSES)), float(rng.uniform(0.3, 0.6)),
                         rng.uniform(0, buf.t.shape[1]), rng.uniform(0, buf.t.shape[0]), w, h))
    return {"header": header(stamp, "rgb_camera_link"), "detections": dets}


def _det(stamp: int, klass: str, score: float, cx: float, cy: float, w: float, h: float) -> dict[str, Any]:
    return {"header": header(stamp, "rgb_camera_link"),
            "results": [{"hypothesis": {"class_id": klass, "score": score},
                         "pose": {"pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0},
                                           "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                                  "covariance": [0.0] * 36}}],
            "bbox": {"center": {"position": {"x": float(cx), "y": float(cy)}, "theta": 0.0},
                     "size_x": float(w), "size_y": float(h)}, "id": ""}


def _tips(d: demo_mod.Demo, t: float) -> dict[str, Array]:
    return {side: d.hands[side].at(t) for side in ("left", "right")}


def _camera_stream(d: demo_mod.Demo, opts: SynthOptions, r: dict[str, Array], seed: int) -> Iterator[tuple[int, str, str, dict[str, Any]]]:
    rng = np.random.default_rng([seed, 11])
    world_T_rgb = r["world_T_base"] @ r["base_T_rgb"]
    cam = Camera(opts.width, opts.height, r["k"], r["d"], world_T_rgb)
    static = empty_buffers(cam)
    for prim in static_scene(d):
        draw(cam, static, prim)
    n = int(d.duration * opts.rate_hz)
    for i in range(n + 1):
        t = i / opts.rate_hz
        stamp = BASE_NS + int(round(t * 1e9))
        buf = static.copy()
        for prim in dynamic_prims(d, t):
            draw(cam, buf, prim)
        colour, depth = shade(cam, buf, rng)
        if opts.photos:
            paste_photos(colour, cam, buf, d, t)
        log = stamp + int(rng.uniform(25e6, 45e6))
        # --no-depth: as foa import writes a video (an uncalibrated camera in the image plane, no depth)
        info = (uncalibrated_camera_info(opts.width, opts.height, stamp) if opts.no_depth else
                camera_info(opts.width, opts.height, r["k"], r["d"], stamp, "rgb_camera_link"))
        yield log, "/rgb/camera_info", "sensor_msgs/CameraInfo", info
        yield log, *_colour_msg(colour, stamp, opts, IMAGE_PLANE if opts.no_depth else "rgb_camera_link")
        if not opts.no_depth:
            yield (log + 2_000_000, "/depth_to_rgb/image_raw", "sensor_msgs/Image",
                   image(stamp + 1_000, "rgb_camera_link", depth, "16UC1"))
        if opts.detections:
            yield log + 60_000_000, "/detections", "vision_msgs/Detection2DArray", _detections(d, buf, rng, stamp)


_SPRITES: dict[tuple[str, str], np.ndarray] = {}


def _hue(bgr: tuple[int, int, int]) -> int:
    """OpenCV's 8-bit hue (0..179) of one BGR colour."""
    return int(cv2.cvtColor(np.array([[bgr]], dtype=np.uint8), cv2.COLOR_BGR2HSV)[0, 0, 0])


def _sprite(klass: str, colour: str) -> np.ndarray:
    """The photograph of ``klass`` (BGRA), its own colour's pixels turned ``colour`` where that is another.

    One photograph stands for every object of its class, so a twin in another colour (the moved condition's
    distractor, a white cup beside the red one) needs its picture recoloured, or the verbal FoA's colour cannot
    tell them apart and the condition measures nothing: the pixels of the photograph's own hue (within 12 of
    OpenCV's 180) take the colour's hue, or lose their saturation and lighten (white) or darken (black). Other
    hues (the coffee in the cup, a highlight) stay.
    """
    key = (klass, colour)
    if key not in _SPRITES:
        path = Path(__file__).resolve().parent / "sprites" / f"{klass}.png"
        image = np.asarray(cv2.imread(str(path), cv2.IMREAD_UNCHANGED))
        own = demo_mod.PHOTO_KINDS[klass][2][0]
        if colour != own and colour in COLOURS_BGR:
            hsv = cv2.cvtColor(np.ascontiguousarray(image[..., :3]), cv2.COLOR_BGR2HSV).astype(np.int32)
            own_hue = _hue(COLOURS_BGR[own])
            gap = np.abs(hsv[..., 0] - own_hue)
            mask = (np.minimum(gap, 180 - gap) <= 12) & (hsv[..., 1] >= 64)
            if colour == "white":
                hsv[..., 1] = np.where(mask, hsv[..., 1] // 10, hsv[..., 1])
                hsv[..., 2] = np.where(mask, 255 - (255 - hsv[..., 2]) // 4, hsv[..., 2])
            elif colour == "black":
                hsv[..., 1] = np.where(mask, hsv[..., 1] // 3, hsv[..., 1])
                hsv[..., 2] = np.where(mask, hsv[..., 2] // 5, hsv[..., 2])
            else:
                hue = _hue(COLOURS_BGR[colour])
                hsv[..., 0] = np.where(mask, hue, hsv[..., 0])
            image = image.copy()
            image[..., :3] = cv2.cvtColor(hsv.astype(np.uint8), cv2.COLOR_HSV2BGR)
        _SPRITES[key] = image
    return _SPRITES[key]


def paste_photos(colour: np.ndarray, cam: Camera, buf: Buffers, d: demo_mod.Demo, t: float) -> None:
    """Draw each photographed object's picture over its silhouette, behind whatever is nearer."""
    for obj in d.objects:
        if obj.class_id not in demo_mod.PHOTO_KINDS:
            continue
        centre = d.object_centre(obj, t)
        radius = max(obj.size) if obj.shape == "cylinder" else obj.size[0]
        cam_p = (centre - cam.origin) @ cam.pose[:3, :3]
        if cam_p[2] <= 0.1:
            continue
        uv, _ = cv2.projectPoints(cam_p[None, :], np.zeros(3), np.zeros(3), cam.k, cam.d)
        u, v = uv[0, 0]
        half = cam.k[0, 0] * radius * 1.15 / cam_p[2]
        sprite = _sprite(obj.class_id, obj.colour)
        scale = 2 * half / max(sprite.shape[:2])
        sw, sh = max(2, int(sprite.shape[1] * scale)), max(2, int(sprite.shape[0] * scale))
        x0, y0 = int(u - sw / 2), int(v + half - sh)
        xa, ya, xb, yb = max(x0, 0), max(y0, 0), min(x0 + sw, cam.width), min(y0 + sh, cam.height)
        if xa >= xb or ya >= yb:
            continue
        patch = cv2.resize(sprite, (sw, sh), interpolation=cv2.INTER_AREA)[ya - y0:yb - y0, xa - x0:xb - x0]
        dist = float(np.linalg.norm(centre - cam.origin))
        visible = (buf.t[ya:yb, xa:xb] >= dist - radius * 1.5)[..., None]
        alpha = patch[..., 3:] / 255.0 * visible
        region = colour[ya:yb, xa:xb]
        region[:] = (patch[..., :3] * alpha + region * (1 - alpha)).astype(np.uint8)


def _colour_msg(colour: np.ndarray, stamp: int, opts: SynthOptions, frame_id: str) -> tuple[str, str, dict[str, Any]]:
    if opts.colour_format == "jpeg":
        ok, data = cv2.imencode(".jpg", colour, [cv2.IMWRITE_JPEG_QUALITY, 90])
        return "/rgb/image_raw/compressed", "sensor_msgs/CompressedImage", {
            "header": header(stamp, frame_id), "format": "jpeg", "data": data.tobytes()}
    return "/rgb/image_raw", "sensor_msgs/Image", image(stamp, frame_id, cv2.cvtColor(colour, cv2.COLOR_BGR2BGRA), "bgra8")


def dynamic_prims(d: demo_mod.Demo, t: float) -> list[Primitive]:
    prims = _person_prims(demo_mod.body_joints(d.person, _tips(d, t)), d.shirt, PERSON_ID)
    if d.bystander is not None:
        prims += _person_prims(_bystander_joints(d.bystander, t), (80, 80, 80), BYSTANDER_ID)
    for obj in d.objects:
        if d.moved(obj):
            prims.append(_object_prim(obj, d.object_centre(obj, t)))
    if d.appliance is not None:
        centre, half, rot = d.appliance.door(d.door_angle(t))
        face = fronts.door(2 * half[0], 2 * half[2]) if d.appliance.drawn else None
        prims.append(Primitive("box", centre, half, np.array([215, 215, 210.0]), d.appliance.ident, rot, face))
        prims.append(Primitive("sphere", d.appliance.handle(d.door_angle(t)), np.array([0.02]),
                               np.array([60, 60, 60.0]), d.appliance.ident))
    return prims


def skeleton_rate(d: demo_mod.Demo, opts: SynthOptions) -> float:
    """The body tracker's rate: the options', or the one drawn for this demonstration."""
    return opts.skeleton_hz if opts.skeleton_hz > 0 else d.kinematics.skeleton_hz


HAND_JOINTS = {"left": (8, 9, 10), "right": (15, 16, 17)}  # hand, hand tip, thumb (Azure Kinect)
HANDTIP = {side: joints[1] for side, joints in HAND_JOINTS.items()}


def _skeleton_stream(d: demo_mod.Demo, opts: SynthOptions, r: dict[str, Array], seed: int) -> Iterator[tuple[int, str, str, dict[str, Any]]]:
    """The body tracker's output: every joint with a real tracker's jitter, the hand tips off the fingertips,
    runs of only-inferred hand joints, and dropped frames (figures: synth/tracker.py)."""
    rng = np.random.default_rng([seed, 12])
    noise = tracker.TrackerNoise()
    depth_T_world = invert(r["world_T_base"] @ r["base_T_depth"])
    hz = skeleton_rate(d, opts)
    times = np.arange(int(d.duration * hz) + 1) / hz + 0.013
    bodies = [(1, np.stack([demo_mod.body_joints(d.person, _tips(d, t)) for t in times]))]
    if d.bystander is not None:
        bodies.append((2, np.stack([_bystander_joints(d.bystander, t) for t in times])))
    offset = np.array(d.kinematics.tip_offset_m)
    observed = []
    for body_id, joints in bodies:
        seen = joints.copy()
        if body_id == 1:
            for side in ("left", "right"):
                seen[:, HANDTIP[side]] += offset
        speed = np.linalg.norm(np.gradient(joints, times, axis=0), axis=2)  # n x 32
        for j in range(joints.shape[1]):
            seen[:, j] += noise.jitter(rng, speed[:, j])
        for side in ("left", "right"):
            inferred = noise.inferred(rng, len(times), hz)
            error = noise.inferred_error(rng, inferred, hz)
            for j in HAND_JOINTS[side]:
                seen[:, j] += error
        observed.append((body_id, seen))
    dropped = rng.random(len(times)) < noise.dropped_share
    rgb_T_world = invert(r["world_T_base"] @ r["base_T_rgb"])
    for i, t in enumerate(times):
        if dropped[i]:
            continue
        stamp = BASE_NS + int(round(t * 1e9))
        markers = []
        for body_id, seen in observed:
            if opts.no_depth:  # the joints' pixels in the colour camera: the hand looks smaller as it goes farther
                cam = apply(rgb_T_world, seen[i])
                uv = cv2.projectPoints(cam, np.zeros(3), np.zeros(3), r["k"], r["d"])[0][:, 0, :]
                for j, (p, (u, v)) in enumerate(zip(cam, uv)):
                    if p[2] > 0.05:
                        markers.append(joint_marker(stamp, body_id * 100 + j, (float(u), float(v), 0.0), IMAGE_PLANE))
                continue
            local = apply(depth_T_world, seen[i])
            for j, p in enumerate(local):
                markers.append(joint_marker(stamp, body_id * 100 + j, p, "depth_camera_link"))
        yield stamp + int(rng.uniform(30e6, 60e6)), "/body_tracking_data", "visualization_msgs/MarkerArray", {"markers": markers}


def _tf_stream(d: demo_mod.Demo, r: dict[str, Array]) -> Iterator[tuple[int, str, str, dict[str, Any]]]:
    yield BASE_NS, "/tf_static", "tf2_msgs/TFMessage", {"transforms": [
        transform_stamped("camera_base", "rgb_camera_link", r["base_T_rgb"], BASE_NS),
        transform_stamped("camera_base", "depth_camera_link", r["base_T_depth"], BASE_NS)]}
    for i in range(int(d.duration * 10) + 1):
        stamp = BASE_NS + i * 100_000_000
        yield stamp + 1_000_000, "/tf", "tf2_msgs/TFMessage", {"transforms": [transform_stamped("world", "camera_base", r["world_T_base"], stamp)]}


def _transcript_stream(d: demo_mod.Demo) -> Iterator[tuple[int, str, str, dict[str, Any]]]:
    times = d.message_times or [0.3, max(d.grasp_t - 0.2, 0.6)]
    for t, text in zip(times, d.instruction):
        yield BASE_NS + int(t * 1e9), "/transcript", "std_msgs/String", {"data": text}


DEFINITION = ("grasp: the first moment the true fingertip touches the target's surface (the handle's, to open); "
              "release: the last moment it touches it")


def truth(d: demo_mod.Demo, name: str, seed: int, opts: SynthOptions) -> dict[str, Any]:
    """The sidecar ground truth (schema foa.truth/v1); no pipeline stage reads it."""
    def when(t: float) -> dict[str, Any]:
        return {"stamp_ns": BASE_NS + int(round(t * 1e9)), "t": round(t, 6)}

    tip_t = np.arange(0, d.duration, 1 / skeleton_rate(d, opts)) + 0.013
    out: dict[str, Any] = {
        "schema": "foa.truth/v1", "recording": name, "scenario": d.scenario, "condition": d.condition,
        "seed": seed, "frame": "world", "start_ns": BASE_NS, "instruction": " ".join(d.instruction),
        "task": "pick-place" if d.scenario == "pick-place" else "rotate-linkage",
        "hand": d.hand, "grasp": when(d.grasp_t), "release": when(d.release_t), "definition": DEFINITION,
        "kinematics": {**dataclasses.asdict(d.kinematics), "skeleton_hz": skeleton_rate(d, opts)},
        "synth": dataclasses.asdict(opts),
        "objects": [{"id": o.ident, "class_id": o.class_id, "color": o.colour,
                     "position": [round(float(v), 6) for v in o.centre]} for o in d.objects],
        "handtip": {"hand": d.hand, "stamps_ns": [BASE_NS + int(round(t * 1e9)) for t in tip_t],
                    "xyz": [[round(float(v), 5) for v in d.hands[d.hand].at(t)] for t in tip_t]},
    }
    if d.target is not None:
        out["target"] = {"class_id": d.target.class_id, "color": d.target.colour,
                         "grasp_position": [round(float(v), 6) for v in d.target.centre],
                         "release_position": [round(float(v), 6) for v in d.carry.points[-1]]}
        if opts.no_depth:  # (foa's positions are the image's pixels then, not the world's metres)
            del out["target"]["release_position"]
    if d.appliance is not None:
        a = d.appliance
        out["target"] = {"class_id": a.class_id, "color": None, "position": [round(float(v), 6) for v in a.centre]}
        out["hinge"] = {"point": [round(float(v), 6) for v in a.hinge], "axis": [0.0, 0.0, 1.0]}
        out["radius"] = round(float(np.linalg.norm((a.handle(0.0) - a.hinge)[:2])), 6)
        out["angle"] = round(a.max_angle, 6)

    def moved(m: demo_mod.Move) -> dict[str, Any]:
        return {"task": "pick-place", "class_id": m.obj.class_id, "color": m.obj.colour, "hand": m.hand,
                "grasp": when(m.grasp_t), "release": when(m.release_t),
                "grasp_position": [round(float(v), 6) for v in m.obj.centre],
                "release_position": [round(float(v), 6) for v in m.carry.points[-1]]}

    first = {"task": out["task"], "class_id": out["target"]["class_id"], "color": out["target"]["color"], "hand": d.hand,
             "grasp": out["grasp"], "release": out["release"]}
    out["steps"] = [first] + [moved(m) for m in d.moves if m.said]  # every manipulation said, in order
    out["moved"] = [moved(m) for m in d.moves if not m.said]  # objects moved but never named
    return out


def already_written(scenario: str, condition: str, seed: int, out: Path, opts: SynthOptions) -> bool:
    """Whether ``out`` and its truth stand, written for this scenario, condition, seed and options (a truth written
    before the option ``steps`` was, of one step and without a moved distractor, stands for ``steps: 1``)."""
    try:
        data = json.loads(out.with_name(f"{out.stem}.truth.json").read_text())
    except (OSError, ValueError):
        return False
    if not (out.is_file() and isinstance(data, dict) and data.get("seed") == seed and data.get("scenario") == scenario
            and data.get("condition") == condition and isinstance(data.get("synth"), dict)):
        return False
    written = {"steps": 1, **data["synth"]}
    return written == dataclasses.asdict(opts) and ("moved" in data or condition not in ("moved", "both"))


def synthesize(scenario: str, condition: str, seed: int, out: Path, opts: SynthOptions) -> dict[str, Any]:
    """Write one recording to ``out`` (atomically) and its truth beside it; returns the truth."""
    d = demo_mod.build(scenario, condition, seed, opts.photos, opts.duration, opts.skeleton_hz, opts.steps)
    r = rig(opts.width, opts.height, view_of(scenario, opts.photos))
    streams = [_camera_stream(d, opts, r, seed), _skeleton_stream(d, opts, r, seed)]
    if not opts.no_depth:
        streams.append(_tf_stream(d, r))
    if opts.transcript:
        streams.append(_transcript_stream(d))
    tmp = out.with_name(out.name + ".part")
    with RecordingWriter(tmp) as writer:
        for log, topic, msg_type, msg in heapq.merge(*streams, key=lambda item: item[0]):
            writer.write(topic, msg_type, msg, log)
    name = out.stem
    data = truth(d, name, seed, opts)
    truth_path = out.with_name(f"{name}.truth.json")
    tmp_truth = truth_path.with_name(truth_path.name + ".part")
    tmp_truth.write_text(json.dumps(data, indent=1) + "\n")
    tmp.replace(out)
    tmp_truth.replace(truth_path)
    return data
