"""The stage runner's shared parts: the cache check, the recording shared by the stages, where artifacts came from.

Nothing here is specific to a stage; each stage's I/O is in its room
(foa_cli/stages/*/stage.py).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

from foa_cli import __version__, artifacts
from foa_cli.config import Config
from foa_cli.errors import ArtifactError
from foa_cli.recording.reader import Recording

# -- the stage contract: a lock entry per stage, in the manner of dvc's lock file ---------------------
LOCK_JSON = "foa.lock"
LOCK_SCHEMA = "foa.lock/v1"


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _lock(folder: Path) -> dict[str, Any]:
    try:
        doc = json.loads((folder / LOCK_JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(doc, dict) or doc.get("schema") != LOCK_SCHEMA or not isinstance(doc.get("stages"), dict):
        return {}
    result: dict[str, Any] = doc["stages"]
    return result


def fresh(folder: Path, stage: str, key: str, force: bool = False, deps: tuple[str, ...] = ()) -> bool:
    """Whether ``stage`` may be skipped.

    Its lock entry must have these inputs (``key``: the recording's
    fingerprint, the config sections it reads...), the upstream artifacts
    ``deps`` as they were when it ran, and every output it recorded must exist
    with the hash it had when written. A deleted or edited output, an
    upstream artifact rewritten, or another input, reruns it.
    """
    if force:
        return False
    entry = _lock(folder).get(stage)
    if not isinstance(entry, dict) or entry.get("inputs_sha256") != key or not entry.get("outputs"):
        return False
    if sorted(entry.get("deps", {})) != sorted(deps):
        return False
    for name, digest in {**entry.get("deps", {}), **entry["outputs"]}.items():
        try:
            if _sha256(folder / name) != digest:
                return False
        except OSError:
            return False
    return True


def record(folder: Path, stage: str, key: str, outputs: tuple[str, ...], deps: tuple[str, ...] = (), **extra: Any) -> None:
    """Write ``stage``'s lock entry: its inputs' key, the hashes of the upstream artifacts it read (``deps``) and of
    each output (call after the outputs are written)."""
    stages = _lock(folder)
    entry: dict[str, Any] = {"inputs_sha256": key, **extra}
    if deps:
        entry["deps"] = {name: _sha256(folder / name) for name in deps}
    entry["outputs"] = {name: _sha256(folder / name) for name in outputs}
    stages[stage] = entry
    doc = {"schema": LOCK_SCHEMA, "foa_version": __version__, "stages": dict(sorted(stages.items()))}
    artifacts.write_atomic(folder / LOCK_JSON, (json.dumps(doc, indent=2) + "\n").encode())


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
