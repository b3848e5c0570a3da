"""The stage runner's shared parts: the cache check, the recording shared by the stages, where artifacts came from.

Nothing here is specific to a stage; each stage's I/O is in its room
(foa_cli/stages/*/stage.py).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Optional

import yaml

from foa_cli import artifacts
from foa_cli.config import Config
from foa_cli.errors import ArtifactError
from foa_cli.recording.reader import Recording


# -- caching -------------------------------------------------------------------------------
def cached(path: Path, key: str, force: bool) -> Optional[dict[str, Any]]:
    """The artifact at ``path`` when it was made from the same inputs (key), else None."""
    if force or not path.exists():
        return None
    try:
        if path.suffix == ".npz":
            meta = json.loads(str(artifacts.read_npz(path)["meta"]))
        elif path.suffix == ".yaml":
            meta = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
        else:
            meta = json.loads(path.read_text(encoding="utf-8"))
    except (ArtifactError, OSError, ValueError, KeyError, yaml.YAMLError):
        return None
    return meta if isinstance(meta, dict) and meta.get("inputs_sha256") == key else None


SOURCE_JSON = "source.json"
_OPEN: dict[tuple[str, Any], tuple[Recording, str]] = {}  # (path, recording config) -> the Recording, its fingerprint


def shared_recording(recording: Path, cfg: Config) -> Recording:
    """One Recording per path and recording config in this process: stages share what it has read.

    A file changed on disk since (another fingerprint) is opened afresh.
    """
    key = (str(Path(recording).resolve()), cfg.recording)
    held = _OPEN.get(key)
    if held is not None and held[0].fingerprint() == held[1]:
        return held[0]
    _OPEN.clear()
    rec = Recording(recording, cfg.recording)
    _OPEN[key] = (rec, rec.fingerprint())
    return rec


def note_source(rec: Recording, out: Path) -> None:
    """OUT/NAME/source.json: which recording made the artifacts (for foa plot); not an artifact of the method."""
    path = artifacts.stage_dir(out, rec.name) / SOURCE_JSON
    doc = {"recording": str(rec.path.resolve()), "fingerprint": rec.fingerprint()}
    if not path.exists() or json.loads(path.read_text(encoding="utf-8") or "{}") != doc:
        artifacts.write_atomic(path, (json.dumps(doc, indent=2) + "\n").encode())


def source_of(folder: Path) -> Path:
    """The recording that made the artifacts in ``folder``."""
    try:
        return Path(json.loads((folder / SOURCE_JSON).read_text(encoding="utf-8"))["recording"])
    except (FileNotFoundError, KeyError, ValueError):
        raise ArtifactError(f"{folder}: no {SOURCE_JSON}; give the recording with --recording REC") from None


def stamp_t(rec: Recording, stamp: int) -> float:
    """Seconds from the recording's start, to the microsecond (as artifacts give them)."""
    return round(float(rec.t(stamp)), 6)
