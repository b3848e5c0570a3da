"""The fast MarkerArray decoder agrees with mcap_ros2's on every field foa reads."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from mcap_ros2._dynamic import generate_dynamic, serialize_dynamic

from foa_cli.recording import decode, fastcdr
from foa_cli.recording.msgdefs import msgdef
from foa_cli.recording.writer import joint_marker

HUMBLE = msgdef("visualization_msgs/MarkerArray")
FOXY = HUMBLE.replace("string texture_resource\nsensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\n", "") \
             .replace("MeshFile mesh_file\n", "")


def _codec(text: str) -> tuple:  # type: ignore[type-arg]
    name = "visualization_msgs/msg/MarkerArray"
    return serialize_dynamic(name, text)[name], generate_dynamic(name, text)[name]


def _foxy(marker: dict) -> dict:  # type: ignore[type-arg]
    return {k: v for k, v in marker.items() if k not in ("texture_resource", "texture", "uv_coordinates", "mesh_file")}


def test_layouts_are_recognised() -> None:
    assert fastcdr.layout(HUMBLE) == "humble"
    assert fastcdr.layout(FOXY) == "foxy"
    assert fastcdr.layout(msgdef("sensor_msgs/Image")) is None


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 31), st.floats(-5, 5), st.floats(-5, 5), st.floats(0.2, 6),
                          st.sampled_from([0, 2, 3]), st.text(max_size=5), st.integers(0, 3)), max_size=40),
       st.sampled_from(["humble", "foxy"]))
def test_fast_decoder_matches_mcap_ros2(markers: list, kind: str) -> None:  # type: ignore[type-arg]
    encode, generic = _codec(HUMBLE if kind == "humble" else FOXY)
    msgs = []
    for body, joint, x, y, z, action, text, npoints in markers:
        m = joint_marker(1_760_000_000_123_456_789 + joint, body * 100 + joint, np.array([x, y, z]), "depth_camera_link")
        m.update(action=action, text=text, ns=text[::-1], points=[{"x": 1.0, "y": 2.0, "z": 3.0}] * npoints)
        msgs.append(m if kind == "humble" else _foxy(m))
    data = encode({"markers": msgs})
    assert fastcdr.decode_markers(data, kind) == decode.markers(generic(data))


def test_truncated_data_raises() -> None:
    encode, _ = _codec(HUMBLE)
    data = encode({"markers": [joint_marker(1, 16, np.zeros(3), "depth_camera_link")] * 3})
    with pytest.raises((ValueError, struct.error)):
        fastcdr.decode_markers(data[: len(data) // 2], "humble")


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 31), st.floats(-5, 5), st.floats(-5, 5), st.floats(0.2, 6),
                          st.sampled_from([0, 0, 0, 2, 3])), min_size=4, max_size=40),
       st.sampled_from(["humble", "foxy"]), st.text(max_size=4), st.one_of(st.none(), st.integers(0, 39)),
       st.integers(0, 2))
def test_alike_markers_read_at_once_match_mcap_ros2(markers: list, kind: str, ns: str, odd: int | None,  # type: ignore[type-arg]
                                                     npoints: int) -> None:
    """A tracker's message (every marker alike but id, action and pose) takes the numpy path; one marker unlike
    the rest (another ns, so another length) sends the message back to the marker-by-marker path. Both agree
    with mcap_ros2."""
    encode, generic = _codec(HUMBLE if kind == "humble" else FOXY)
    msgs = []
    for i, (body, joint, x, y, z, action) in enumerate(markers):
        m = joint_marker(1_760_000_000_123_456_789, body * 100 + joint, np.array([x, y, z]), "depth_camera_link")
        m.update(action=action, ns=ns + ("x" if i == odd else ""), points=[{"x": 1.0, "y": 2.0, "z": 3.0}] * npoints)
        msgs.append(m if kind == "humble" else _foxy(m))
    data = encode({"markers": msgs})
    assert fastcdr.decode_markers(data, kind) == decode.markers(generic(data))
    r = fastcdr._Reader(data)
    took_numpy = fastcdr._alike(data, r, r.u32(), kind) is not None
    if odd is not None and odd < len(markers):
        assert not took_numpy


def test_a_body_trackers_message_is_read_at_once() -> None:
    """32 joints as the Azure Kinect driver (and foa synth) writes them: the numpy path, the same joints."""
    encode, generic = _codec(HUMBLE)
    data = encode({"markers": [joint_marker(1_760_000_000_5, 100 + j, np.array([j, -j, 2.0]), "depth_camera_link")
                               for j in range(32)]})
    r = fastcdr._Reader(data)
    fast = fastcdr._alike(data, r, r.u32(), "humble")
    assert fast is not None and fast == decode.markers(generic(data)) and len(fast) == 32
