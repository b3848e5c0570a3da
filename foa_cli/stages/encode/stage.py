"""The encode stage's I/O: task_model.yaml from parse.json, detect.json and the hand's path."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import yaml

from foa_cli import artifacts, pipeline
from foa_cli.config import Config
from foa_cli.errors import ArtifactError, IncompleteModelError
from foa_cli.geometry import Array
from foa_cli.stages.detect.stage import Detected, read_detected, require_events
from foa_cli.stages.encode.model import TaskModel, encode, step_events
from foa_cli.stages.parse.stage import read_parsed

_ENCODE_DEPS = (artifacts.PARSE_JSON, artifacts.DETECT_JSON)


def encode_recording(cfg: Config, recording: Path, out: Path, force: bool = False) -> TaskModel:
    """task_model.yaml: the task templates filled from the verbal FoA (paper III-C)."""
    rec = pipeline.shared_recording(recording, cfg)
    folder = artifacts.stage_dir(out, rec.name)
    parsed = read_parsed(folder)
    detected = read_detected(folder)
    require_events(recording, detected, cfg)
    key = artifacts.digest("encode", detected.inputs_sha256, parsed.inputs_sha256, dataclasses.asdict(cfg.encode))
    path = folder / artifacts.TASK_MODEL_YAML
    if pipeline.fresh(folder, "encode", key, force, _ENCODE_DEPS):
        model = _read_yaml(path)
    else:
        skeleton = rec.skeleton()
        paths: dict[int, Array] = {}
        for k, st in enumerate(step_events(detected)):
            if st.grasp is not None and st.release is not None:
                joint = cfg.recording.handtip_left if st.grasp.hand == "left" else cfg.recording.handtip_right
                span = (skeleton.stamps_ns >= st.grasp.stamp_ns) & (skeleton.stamps_ns <= st.release.stamp_ns)
                paths[k] = skeleton.joint(joint)[span]
        model = encode(parsed.result, detected, paths, cfg.encode, key, rec.plane_scale if rec.image_plane else None)
        doc = model.to_doc(artifacts.TASK_MODEL_SCHEMA)
        artifacts.write_atomic(path, yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=120).encode())
        pipeline.record(folder, "encode", key, (artifacts.TASK_MODEL_YAML,), _ENCODE_DEPS, config_sha256=cfg.digest("recording", "encode"))
    require_complete(recording, detected, path)
    return model


def require_complete(recording: Path, detected: Detected, path: Path) -> None:
    """IncompleteModelError, naming each step without a grasp and release, when the model has several steps."""
    steps = detected.steps
    lacking = [(k, st) for k, st in enumerate(steps) if st.grasp is None or st.release is None]
    if len(steps) > 1 and lacking:
        said = "; ".join(f"step {k + 1} ({st.object.name}): {st.missing or 'no grasp or release'}" for k, st in lacking)
        raise IncompleteModelError(f"{recording}: {len(lacking)} of {len(steps)} steps not found ({said}); "
                                   f"{path} has the other steps, unfilled ones without grasp and release")


def _read_yaml(path: Path) -> TaskModel:
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as err:
        raise ArtifactError(f"{path}: not readable YAML ({err}); rerun foa encode --force") from err
    if not isinstance(doc, dict) or doc.get("schema") != artifacts.TASK_MODEL_SCHEMA:
        raise ArtifactError(f"{path}: not a {artifacts.TASK_MODEL_SCHEMA} task model; rerun foa encode --force")
    try:
        return TaskModel.from_doc(doc)
    except (KeyError, TypeError, ValueError, IndexError) as err:
        raise ArtifactError(f"{path}: a field is missing or malformed ({err}); rerun foa encode --force") from err


def _where(event: dict[str, Any]) -> dict[str, Any]:
    return {"stamp_ns": event["stamp_ns"], "t": event["t"], "location": event["voxel"], "position": event["position"]}
