"""Which topic fills which role: configured names first, then message types."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Optional

from foa_cli.config import Topics
from foa_cli.errors import AmbiguousTopicError, MissingTopicError
from foa_cli.recording.decode import COLOUR_ENCODINGS, DEPTH_ENCODINGS

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
ROLE_TYPES: dict[str, tuple[str, ...]] = {
    "colour": (IMAGE, COMPRESSED),
    "depth": (IMAGE,),
    "camera_info": ("sensor_msgs/msg/CameraInfo",),
    "skeleton": ("visualization_msgs/msg/MarkerArray",),
    "tf_static": ("tf2_msgs/msg/TFMessage",),
    "tf": ("tf2_msgs/msg/TFMessage",),
    "transcript": ("std_msgs/msg/String",),
    "detections": ("vision_msgs/msg/Detection2DArray",),
    "imu": ("sensor_msgs/msg/Imu",),
}
# TF topics share one type; only their names tell them apart.
_BY_NAME_ONLY = {"tf", "tf_static"}


def normalise_type(name: str) -> str:
    """``pkg/Name`` and ``pkg/msg/Name`` both as ``pkg/msg/Name``."""
    parts = name.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else name


@dataclass
class Role:
    """How a role was filled: its topic, and how it was found."""

    name: str
    topic: Optional[str]
    how: str  # "configured", "by type", "missing", "ambiguous"
    candidates: list[str] = field(default_factory=list)


def _is_colour(enc: str) -> bool:
    return enc.lower() in COLOUR_ENCODINGS or "jpeg" in enc.lower() or "png" in enc.lower()


def resolve_roles(
    types: dict[str, str],
    topics: Topics,
    peek_encoding: Callable[[str], str],
) -> dict[str, Role]:
    """Assign a topic to every role; ``types`` maps topic to normalised type."""
    roles: dict[str, Role] = {}
    for name, wanted in ROLE_TYPES.items():
        configured = [getattr(topics, name)]
        if name == "colour":
            configured.append(topics.colour_compressed)
        hit = next((t for t in configured if types.get(t) in wanted), None)
        if hit is not None:
            roles[name] = Role(name, hit, "configured")
            continue
        if name in _BY_NAME_ONLY:
            roles[name] = Role(name, None, "missing")
            continue
        taken = {r.topic for r in roles.values() if r.topic}
        cands = sorted(t for t, ty in types.items() if ty in wanted and t not in taken)
        if name == "colour":
            cands = [t for t in cands if types[t] == COMPRESSED or _is_colour(peek_encoding(t))]
        elif name == "depth":
            cands = [t for t in cands if peek_encoding(t) in DEPTH_ENCODINGS]
        if len(cands) == 1:
            roles[name] = Role(name, cands[0], "by type", cands)
        elif cands:
            roles[name] = Role(name, None, "ambiguous", cands)
        else:
            roles[name] = Role(name, None, "missing")
    return roles


def require(path: str, role: Role, configured: str) -> str:
    """The role's topic, or the error that tells the user what to set."""
    if role.topic is not None:
        return role.topic
    key = f"recording.topics.{role.name}"
    if role.how == "ambiguous":
        raise AmbiguousTopicError(
            f"{path}: several topics could be the {role.name}: {', '.join(role.candidates)}; "
            f"choose one with --set {key}=TOPIC"
        )
    raise MissingTopicError(
        f"{path}: no {role.name} topic ({configured} is not in the recording, and no topic of type "
        f"{' or '.join(ROLE_TYPES[role.name])} was found); record it, or name it with --set {key}=TOPIC"
    )
