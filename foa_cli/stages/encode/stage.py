"""The encode stage's I/O: task_model.yaml from parse.json, detect.json and the hand's path."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import yaml

from foa_cli import __version__, artifacts, pipeline
from foa_cli.config import Config
from foa_cli.errors import ArtifactError
from foa_cli.stages.detect.stage import require_events
from foa_cli.stages.encode.templates import position_parameters, task_group

_ENCODE_DEPS = (artifacts.PARSE_JSON, artifacts.DETECT_JSON)


def encode_recording(cfg: Config, recording: Path, out: Path, force: bool = False) -> dict[str, Any]:
    """task_model.yaml: the task templates filled from the verbal FoA (paper III-C)."""
    rec = pipeline.shared_recording(recording, cfg)
    folder = artifacts.stage_dir(out, rec.name)
    parse_doc = artifacts.read_json(folder / artifacts.PARSE_JSON, artifacts.PARSE_SCHEMA)
    det = artifacts.read_json(folder / artifacts.DETECT_JSON, artifacts.DETECT_SCHEMA)
    require_events(recording, det, cfg)
    key = artifacts.digest("encode", det.get("inputs_sha256"), parse_doc.get("inputs_sha256"), dataclasses.asdict(cfg.encode))
    path = folder / artifacts.TASK_MODEL_YAML
    if pipeline.fresh(folder, "encode", key, force, _ENCODE_DEPS):
        return _read_yaml(path)
    skeleton = rec.skeleton()
    hand = det["grasp"]["hand"]
    joint = cfg.recording.handtip_left if hand == "left" else cfg.recording.handtip_right
    span = (skeleton.stamps_ns >= det["grasp"]["stamp_ns"]) & (skeleton.stamps_ns <= det["release"]["stamp_ns"])
    hand_path = skeleton.joint(joint)[span]
    target_name = det["target"]["name"]
    tasks: list[dict[str, Any]] = []
    for group in task_group(parse_doc["tasks"]):
        task: dict[str, Any] = {"type": group["type"], "verbs": group["verbs"], "object": group["object"]}
        if group["object"] and group["object"]["name"] == target_name and not any("grasp" in t for t in tasks):
            task.update(hand=hand, grasp=_where(det["grasp"]), release=_where(det["release"]),
                        **position_parameters(group["type"], hand_path, cfg.encode.waypoint_spacing_m))
        tasks.append(task)
    doc = {"schema": artifacts.TASK_MODEL_SCHEMA, "foa_version": __version__, "inputs_sha256": key, "recording": rec.name,
           "instruction": parse_doc["text"], "frame": det["frame"], "tasks": tasks}
    artifacts.write_atomic(path, yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=120).encode())
    pipeline.record(folder, "encode", key, (artifacts.TASK_MODEL_YAML,), _ENCODE_DEPS, config_sha256=cfg.digest("recording", "encode"))
    return doc


def _read_yaml(path: Path) -> dict[str, Any]:
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as err:
        raise ArtifactError(f"{path}: not readable YAML ({err}); rerun foa encode --force") from err
    if not isinstance(doc, dict) or doc.get("schema") != artifacts.TASK_MODEL_SCHEMA:
        raise ArtifactError(f"{path}: not a {artifacts.TASK_MODEL_SCHEMA} task model; rerun foa encode --force")
    return doc


def _where(event: dict[str, Any]) -> dict[str, Any]:
    return {"stamp_ns": event["stamp_ns"], "t": event["t"], "location": event["voxel"], "position": event["position"]}
