"""A fast decoder for the one hot message: visualization_msgs/MarkerArray of a body tracker.

mcap_ros2's generic decoder builds every field of every marker in Python
(about 14 ms per 32-joint message); this one reads only what foa uses
(header, id, action, position) and steps over the rest by the CDR layout. It
is used only when the recording's schema has exactly the field list it knows
(ROS 2 Humble and later, or Foxy/Galactic without the texture fields); any
other schema goes through the generic decoder. tests/recording/test_fastcdr.py
checks it against mcap_ros2 field by field.
"""

from __future__ import annotations

import re
import struct
from typing import Optional

_HUMBLE = ("header", "ns", "id", "type", "action", "pose", "scale", "color", "lifetime", "frame_locked", "points",
           "colors", "texture_resource", "texture", "uv_coordinates", "text", "mesh_resource", "mesh_file",
           "mesh_use_embedded_materials")
_FOXY = ("header", "ns", "id", "type", "action", "pose", "scale", "color", "lifetime", "frame_locked", "points",
         "colors", "text", "mesh_resource", "mesh_use_embedded_materials")
_U32 = struct.Struct("<I")
_I32x2 = struct.Struct("<iI")
_I32x3 = struct.Struct("<iii")
_F64x3 = struct.Struct("<ddd")

Joint = tuple[int, int, str, int, float, float, float]


def _fields(text: str, name: str) -> Optional[tuple[str, ...]]:
    """Field names of message ``name`` in a concatenated ros2msg schema."""
    blocks = re.split(r"^=+\s*$", text, flags=re.M)
    for i, block in enumerate(blocks):
        lines = block.strip().splitlines()
        header = lines[0].strip() if lines else ""
        if (i == 0 and name == "MarkerArray") or header in (f"MSG: visualization_msgs/{name}", f"MSG: visualization_msgs/msg/{name}"):
            body = lines if i == 0 else lines[1:]
            out = []
            for line in body:
                tokens = line.split("#")[0].split()
                if len(tokens) >= 2 and "=" not in tokens[1]:
                    out.append(tokens[1])
            return tuple(out)
    return None


def layout(schema_text: str) -> Optional[str]:
    """"humble" or "foxy" when the schema's Marker is one this decoder reads, else None."""
    if _fields(schema_text, "MarkerArray") != ("markers",):
        return None
    marker = _fields(schema_text, "Marker")
    return "humble" if marker == _HUMBLE else "foxy" if marker == _FOXY else None


class _Reader:
    __slots__ = ("buf", "pos")

    def __init__(self, buf: bytes) -> None:
        self.buf = buf
        self.pos = 4  # the CDR encapsulation header

    def align(self, n: int) -> None:
        self.pos += (-(self.pos - 4)) % n

    def u32(self) -> int:
        self.align(4)
        (v,) = _U32.unpack_from(self.buf, self.pos)
        self.pos += 4
        return int(v)

    def string(self) -> str:
        n = self.u32()
        s = self.buf[self.pos:self.pos + max(n - 1, 0)].decode("utf-8", "replace")
        self.pos += n
        return s

    def skip_string(self) -> None:
        n = self.u32()  # (not `self.pos += self.u32()`: that adds to the position before u32 aligns it)
        self.pos += n

    skip_bytes = skip_string

    def skip_array(self, item: int, align: int) -> None:
        n = self.u32()
        if n:
            self.align(align)
            self.pos += n * item


def _marker(r: _Reader, data: bytes, kind: str) -> tuple[int, int, str, int, int, float, float, float, dict[str, int]]:
    """One Marker from ``r.pos``: (sec, nsec, frame, id, action, x, y, z, where each field was)."""
    at: dict[str, int] = {}
    r.align(4)
    at["start"] = r.pos
    sec, nsec = _I32x2.unpack_from(data, r.pos)
    r.pos += 8
    frame = r.string().lstrip("/")
    r.skip_string()  # ns
    r.align(4)
    at["id"] = r.pos
    ident, _, action = _I32x3.unpack_from(data, r.pos)
    r.pos += 12
    r.align(8)
    at["xyz"] = r.pos
    x, y, z = _F64x3.unpack_from(data, r.pos)
    r.pos += 7 * 8 + 3 * 8  # pose (position, orientation), scale
    r.pos += 4 * 4  # color
    r.align(4)
    r.pos += 8  # lifetime
    r.pos += 1  # frame_locked
    r.skip_array(24, 8)  # points
    r.skip_array(16, 4)  # colors
    if kind == "humble":
        r.skip_string()  # texture_resource
        r.align(4)
        r.pos += 8  # texture.header.stamp
        r.skip_string()  # texture.header.frame_id
        r.skip_string()  # texture.format
        r.skip_bytes()  # texture.data
        r.skip_array(8, 4)  # uv_coordinates
    r.skip_string()  # text
    r.skip_string()  # mesh_resource
    if kind == "humble":
        r.skip_string()  # mesh_file.filename
        r.skip_bytes()  # mesh_file.data
    r.pos += 1  # mesh_use_embedded_materials
    if r.pos > len(data):
        raise ValueError("MarkerArray CDR ends early")
    at["end"] = r.pos
    return sec, nsec, frame, ident, action, x, y, z, at


def decode_markers(data: bytes, kind: str) -> list[Joint]:
    """(body_id, joint, frame_id, stamp_ns, x, y, z) of every marker not deleted, like decode.markers.

    A body tracker writes every marker of a message alike but for its id and pose: when the first marker's
    bytes, all but those, repeat at a stride that keeps the CDR alignment, the rest are read at once with numpy
    (checked byte for byte); else marker by marker.
    """
    r = _Reader(data)
    n = r.u32()
    if n >= 4:
        fast = _alike(data, r, n, kind)
        if fast is not None:
            return fast
        r = _Reader(data)
        r.u32()
    out: list[Joint] = []
    for _ in range(n):
        sec, nsec, frame, ident, action, x, y, z, _ = _marker(r, data, kind)
        if action in (2, 3):
            continue
        out.append((ident // 100, ident % 100, frame, sec * 1_000_000_000 + nsec, x, y, z))
    return out


def _alike(data: bytes, r: _Reader, n: int, kind: str) -> Optional[list[Joint]]:
    """Every marker at once, when they repeat the first one's bytes (but id, action and pose) at a fixed stride."""
    import numpy as np

    sec, nsec, frame, _, _, _, _, _, at = _marker(r, data, kind)
    second = r.pos + (-(r.pos - 4)) % 4
    stride = second - at["start"]
    size = at["end"] - at["start"]
    if stride % 8 or len(data) != at["start"] + (n - 1) * stride + size:
        return None
    buf = np.frombuffer(data + bytes(stride - size), np.uint8, count=n * stride, offset=at["start"]).reshape(n, stride)
    first = buf[0]
    same = np.ones(stride, bool)
    same[at["id"] - at["start"]:at["id"] - at["start"] + 12] = False  # id, type, action
    same[at["xyz"] - at["start"]:at["xyz"] - at["start"] + 56] = False  # pose
    same[size:] = False  # the padding after the last
    if not (buf[:, same] == first[same]).all():
        return None
    ids = buf[:, at["id"] - at["start"]:at["id"] - at["start"] + 12].copy().view("<i4")
    xyz = buf[:, at["xyz"] - at["start"]:at["xyz"] - at["start"] + 24].copy().view("<f8")
    keep = ~np.isin(ids[:, 2], (2, 3))
    stamp = sec * 1_000_000_000 + nsec
    return [(int(i) // 100, int(i) % 100, frame, stamp, float(p[0]), float(p[1]), float(p[2]))
            for i, p in zip(ids[keep, 0], xyz[keep])]
