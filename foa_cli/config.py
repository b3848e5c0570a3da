"""The typed config: defaults from configs/default.yaml, a user file, ``--set``.

One root dataclass with one section per stage. Unknown keys fail with a
close-match suggestion; types are checked once, when loading, and the error
names the key.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import types
import typing
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Optional, Union

import yaml

from foa_cli.errors import ConfigError

# The defaults ship inside the package (foa_cli/default.yaml, a link to configs/default.yaml in the source tree),
# so that an installed wheel finds them without the source tree.
DEFAULTS_RESOURCE = "default.yaml"


@dataclass(frozen=True)
class Topics:
    colour: str
    colour_compressed: str
    depth: str
    camera_info: str
    skeleton: str
    tf: str
    tf_static: str
    transcript: str
    detections: str
    imu: str


@dataclass(frozen=True)
class RecordingConfig:
    topics: Topics
    env_frame: str
    depth_pair_tolerance_s: float
    skeleton_max_gap_s: float
    body_id: Optional[int]
    handtip_left: int
    handtip_right: int
    salvage: bool
    hands: str
    hands_min_confidence: float
    hands_window_px: int
    hands_depth_band_m: float
    hands_pose: bool
    hands_pose_min_visibility: float
    plane_hand_length_m: float


@dataclass(frozen=True)
class ParseConfig:
    backend: str
    verbs: dict[str, str]
    object_tasks: dict[str, dict[str, str]]
    names: tuple[str, ...]
    quantity_nouns: tuple[str, ...]
    part_nouns: tuple[str, ...]
    motion_nouns: tuple[str, ...]
    fillers: tuple[str, ...]


@dataclass(frozen=True)
class SsdConfig:
    input_width: int
    input_height: int
    coarse_inputs: tuple[tuple[int, ...], ...]
    hand_crops: bool
    crop_px: int
    nms_iou: float
    threads: int


@dataclass(frozen=True)
class LookConfig:
    every_s: float
    near_scale: float
    near_score: float
    coarse_share: float
    linger_s: float
    remember_s: float


@dataclass(frozen=True)
class OnnxConfig:
    model: str
    classes: tuple[str, ...]
    input_size: int
    layout: str


@dataclass(frozen=True)
class MeasureConfig:
    """What detections.npz depends on: the detector, and how each detection is measured."""

    detector: str
    min_score: float
    voxel_size_m: float
    detection_tolerance_s: float
    depth_band_m: float
    min_points: int
    large_object_m: float
    support_share: float
    support_band_m: float
    body_radius_m: float
    background_ring_px: int
    color_min_saturation: float
    color_black_value: float
    color_white_value: float
    points_for: str
    inner_share: float
    occluder_area: float
    occluder_max_iou: float
    plane_cells: str
    look: LookConfig
    ssd: SsdConfig
    onnx: OnnxConfig


@dataclass(frozen=True)
class FoaConfig:
    """What the target-name and attribute FoA depend on: which measured detections are the target."""

    min_score: float
    weak_score: float
    weak_radius_m: float
    weak_radius_extent: float
    weak_gap_s: float
    synonyms: dict[str, str]
    confusions: dict[str, tuple[str, ...]]
    stand_ins: dict[str, tuple[str, ...]]


@dataclass(frozen=True)
class ShapeConfig:
    slice_half_m: float
    slice_top_m: float
    min_points: int
    max_radius_m: float
    max_ratio: float
    tolerance_m: float
    iterations: int
    min_inliers: float


@dataclass(frozen=True)
class SelectConfig:
    measure: MeasureConfig
    foa: FoaConfig
    shape: ShapeConfig


@dataclass(frozen=True)
class DetectConfig:
    max_hand_distance_m: float
    existence_threshold: float
    window_fraction: float
    window_max_s: float
    existence_frames: str
    hidden_hand_s: float
    min_detections: int
    location: str
    places: bool
    place_radius_m: float
    place_max_extent_m: float
    visits: str
    visit_rise_m: float
    change_across: str
    min_voxel_points: int
    contact_margin_m: float
    dwell_gap_s: float
    onset: str
    smooth_samples: int
    contact: str
    surface_ray_m: float
    surface_depth_share: float
    surface_window_s: float
    hold_s: float
    closure_m: float
    closure_max_s: float
    window_at: float
    travel_fallback: bool
    noise_k: float
    speed_tol_mps: float
    speed_smooth_s: float
    max_reach_s: float
    still_search_s: float
    still_half_s: float
    still_by: str
    dwell_seed_s: float
    dwell_end_s: float
    departure_refits: int
    credible_dwell_s: float
    strong_share: float
    pair_overlap_s: float
    said_prior: float
    said_scale_s: float


@dataclass(frozen=True)
class EncodeConfig:
    waypoint_spacing_m: float


@dataclass(frozen=True)
class Config:
    recording: RecordingConfig
    parse: ParseConfig
    select: SelectConfig
    detect: DetectConfig
    encode: EncodeConfig
    source: tuple[str, ...] = field(default=(), compare=False)

    def to_dict(self) -> dict[str, Any]:
        """The config as plain data, without its provenance."""
        data = dataclasses.asdict(self)
        data.pop("source")
        return data

    def digest(self, *sections: str) -> str:
        """sha256 of the named sections (all when none): keys a stage's cache."""
        data = self.to_dict()
        if sections:
            data = {name: data[name] for name in sections}
        text = json.dumps(data, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _defaults_file() -> Path:
    resource = resources.files("foa_cli") / DEFAULTS_RESOURCE
    if not resource.is_file():
        raise ConfigError(f"{resource}: foa's default config is missing from the package; reinstall foa")
    return Path(str(resource))


def _read_yaml(path: Path) -> dict[str, Any]:
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except (yaml.YAMLError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path}: not valid YAML ({err}); fix the file") from err
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a config file must be a mapping of sections")
    return data


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def _parse_override(item: str) -> dict[str, Any]:
    if "=" not in item:
        raise ConfigError(f"--set {item!r}: expected section.key=value")
    dotted, raw = item.split("=", 1)
    value = yaml.safe_load(raw) if raw else ""
    tree: dict[str, Any] = {}
    node = tree
    keys = dotted.strip().split(".")
    for key in keys[:-1]:
        node = node.setdefault(key, {})
    node[keys[-1]] = value
    return tree


def _check_type(value: Any, hint: Any, where: str) -> Any:
    origin = typing.get_origin(hint)
    if origin in (Union, types.UnionType):
        options = typing.get_args(hint)
        if value is None and type(None) in options:
            return None
        inner = [opt for opt in options if opt is not type(None)]
        return _check_type(value, inner[0], where)
    if hint is float and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if hint is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if hint in (str, bool) and isinstance(value, hint):
        return value
    if origin in (list, tuple) and isinstance(value, list):
        (item,) = typing.get_args(hint)[:1]
        return tuple(_check_type(v, item, f"{where}[{i}]") for i, v in enumerate(value))
    if origin is dict and isinstance(value, dict):
        key_t, val_t = typing.get_args(hint)
        return {
            _check_type(k, key_t, where): _check_type(v, val_t, f"{where}.{k}")
            for k, v in value.items()
        }
    name = getattr(hint, "__name__", str(hint))
    raise ConfigError(f"config key {where}: expected {name}, got {value!r}")


def _build(cls: type, data: Any, where: str) -> Any:
    if not isinstance(data, dict):
        raise ConfigError(f"config key {where or '<root>'}: expected a mapping")
    hints = typing.get_type_hints(cls)
    fields = {f.name for f in dataclasses.fields(cls) if f.name != "source"}
    for key in data:
        if key not in fields:
            close = difflib.get_close_matches(str(key), sorted(fields), n=1)
            hint = f"; did you mean {where + '.' if where else ''}{close[0]}?" if close else ""
            raise ConfigError(f"unknown config key {where + '.' if where else ''}{key}{hint}")
    values: dict[str, Any] = {}
    for name in fields:
        key = f"{where}.{name}" if where else name
        if name not in data:
            raise ConfigError(f"config key {key} is missing")
        hint = hints[name]
        if isinstance(hint, type) and dataclasses.is_dataclass(hint):
            values[name] = _build(hint, data[name], key)
        else:
            values[name] = _check_type(data[name], hint, key)
    return cls(**values)


def _check_ranges(cfg: Config) -> None:
    rec = cfg.recording
    if rec.depth_pair_tolerance_s <= 0:
        raise ConfigError("config key recording.depth_pair_tolerance_s must be > 0")
    if rec.skeleton_max_gap_s <= 0:
        raise ConfigError("config key recording.skeleton_max_gap_s must be > 0")
    if not 0 < cfg.select.measure.detection_tolerance_s <= 0.25:  # the one pass hands a frame the boxes within 0.25 s
        raise ConfigError("config key select.measure.detection_tolerance_s must be > 0 and at most 0.25")
    if cfg.parse.backend not in ("auto", "stanza", "spacy"):
        raise ConfigError(f"config key parse.backend: expected auto, stanza or spacy, got {cfg.parse.backend!r}")
    choices = {"recording.hands": (cfg.recording.hands, ("auto", "mediapipe", "none")),
               "select.measure.detector": (cfg.select.measure.detector, ("auto", "recorded", "ssd-coco", "onnx")),
               "select.measure.points_for": (cfg.select.measure.points_for, ("target", "all")),
               "select.measure.plane_cells": (cfg.select.measure.plane_cells, ("sides", "points")),
               "detect.location": (cfg.detect.location, ("points", "centroid")),
               "detect.visits": (cfg.detect.visits, ("auto", "every", "closest")),
               "detect.change_across": (cfg.detect.change_across, ("visit", "dwell")),
               "detect.existence_frames": (cfg.detect.existence_frames, ("detected", "all")),
               "detect.onset": (cfg.detect.onset, ("min-jerk", "margin")),
               "detect.still_by": (cfg.detect.still_by, ("displacement", "spread")),
               "detect.contact": (cfg.detect.contact, ("window", "surface", "stillness")),
               "select.measure.onnx.layout": (cfg.select.measure.onnx.layout, ("yolov8", "yolov5"))}
    for key, (value, allowed) in choices.items():
        if value not in allowed:
            raise ConfigError(f"config key {key}: expected one of {', '.join(allowed)}, got {value!r}")
    positive: dict[str, float] = {"select.measure.voxel_size_m": cfg.select.measure.voxel_size_m, "detect.max_hand_distance_m": cfg.detect.max_hand_distance_m,
                "encode.waypoint_spacing_m": cfg.encode.waypoint_spacing_m, "select.measure.depth_band_m": cfg.select.measure.depth_band_m,
                "select.foa.weak_radius_m": cfg.select.foa.weak_radius_m, "select.foa.weak_gap_s": cfg.select.foa.weak_gap_s}
    positive["recording.hands_depth_band_m"] = rec.hands_depth_band_m
    positive["recording.plane_hand_length_m"] = rec.plane_hand_length_m
    for key in ("slice_half_m", "min_points", "max_radius_m", "max_ratio", "tolerance_m", "iterations", "min_inliers"):
        positive[f"select.shape.{key}"] = getattr(cfg.select.shape, key)
    positive["recording.hands_window_px"] = rec.hands_window_px
    positive["select.measure.look.near_scale"] = cfg.select.measure.look.near_scale
    if cfg.select.measure.look.linger_s < 0:
        raise ConfigError(f"config key select.measure.look.linger_s must be >= 0, got {cfg.select.measure.look.linger_s}")
    if cfg.select.measure.look.every_s < 0:
        raise ConfigError(f"config key select.measure.look.every_s must be >= 0 (0: every frame), got {cfg.select.measure.look.every_s}")
    for key, number in positive.items():
        if not number > 0:
            raise ConfigError(f"config key {key} must be > 0, got {number}")
    bounded: dict[str, float] = {"detect.existence_threshold": cfg.detect.existence_threshold,
                       "detect.window_fraction": cfg.detect.window_fraction, "select.foa.min_score": cfg.select.foa.min_score,
                       "select.foa.weak_score": cfg.select.foa.weak_score, "select.measure.min_score": cfg.select.measure.min_score, "select.foa.weak_radius_extent": cfg.select.foa.weak_radius_extent}
    bounded["recording.hands_min_confidence"] = rec.hands_min_confidence
    bounded["recording.hands_pose_min_visibility"] = rec.hands_pose_min_visibility
    bounded["detect.window_at"] = cfg.detect.window_at
    bounded["detect.surface_depth_share"] = cfg.detect.surface_depth_share
    bounded["select.measure.look.near_score"] = cfg.select.measure.look.near_score
    bounded["select.measure.look.coarse_share"] = cfg.select.measure.look.coarse_share
    for key, number in bounded.items():
        if not 0 <= number <= 1:
            raise ConfigError(f"config key {key} must be within 0..1, got {number}")
    if cfg.select.foa.weak_score < cfg.select.measure.min_score:
        raise ConfigError(f"config key select.foa.weak_score ({cfg.select.foa.weak_score}) is below select.measure.min_score "
                          f"({cfg.select.measure.min_score}), so the detections it would count are never kept; lower select.measure.min_score")
    if cfg.select.foa.weak_score > cfg.select.foa.min_score:
        raise ConfigError(f"config key select.foa.weak_score ({cfg.select.foa.weak_score}) must not exceed select.foa.min_score "
                          f"({cfg.select.foa.min_score}); set it equal to turn the weak detections off")
    for size in cfg.select.measure.ssd.coarse_inputs:
        if len(size) != 2 or min(size) < 32:
            raise ConfigError(f"config key select.measure.ssd.coarse_inputs: each entry is [width, height], at least 32, got {list(size)}")
    for key in ("handtip_left", "handtip_right"):
        if not 0 <= getattr(rec, key) < 32:
            raise ConfigError(f"config key recording.{key} must be a joint index 0..31")


def load_config(path: Optional[Path] = None, overrides: tuple[str, ...] = ()) -> Config:
    """Resolve defaults, then the file at ``path``, then ``section.key=value`` items."""
    defaults = _defaults_file()
    data = _read_yaml(defaults)
    source = [str(defaults)]
    if path is not None:
        data = _merge(data, _read_yaml(path))
        source.append(str(path))
    for item in overrides:
        data = _merge(data, _parse_override(item))
        source.append(f"--set {item}")
    cfg = _build(Config, data, "")
    cfg = dataclasses.replace(cfg, source=tuple(source))
    _check_ranges(cfg)
    result: Config = cfg
    return result
