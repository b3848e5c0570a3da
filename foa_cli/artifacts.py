"""Artifact paths, schemas and atomic writes: the one place that knows them."""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Any

from foa_cli import __version__
from foa_cli.errors import ArtifactError


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise ArtifactError(f"{path.parent}: cannot create the output folder, a file stands there; "
                            "remove it or choose another --out") from None
    except OSError as err:
        raise ArtifactError(f"{path.parent}: cannot create the output folder ({err.strerror})") from err
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    except OSError as err:
        raise ArtifactError(f"{path.parent}: cannot write there ({err.strerror}); choose another --out") from err
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; artifacts are ordinary files
        os.replace(tmp, path)
    except OSError as err:
        Path(tmp).unlink(missing_ok=True)
        raise ArtifactError(f"{path}: cannot write ({err.strerror})") from err


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_json(path: Path, schema: str, payload: dict[str, Any]) -> None:
    """A versioned JSON artifact: schema and foa version first."""
    doc: dict[str, Any] = {"schema": schema, "foa_version": __version__}
    doc.update(payload)
    write_atomic(path, (json.dumps(doc, indent=2, sort_keys=False, ensure_ascii=False) + "\n").encode())


# Artifact names inside OUT/NAME/, one per stage.
PARSE_JSON = "parse.json"
DETECTIONS_NPZ = "detections.npz"
SELECT_NPZ = "select.npz"
SELECT_JSON = "select.json"
DETECT_JSON = "detect.json"
TASK_MODEL_YAML = "task_model.yaml"
# Their schemas: a reader refuses another major version.
PARSE_SCHEMA = "foa.parse/v1"
DETECTIONS_SCHEMA = "foa.detections/v2"  # v2: a sample of each detection's surface points, and the camera's origin
SELECT_SCHEMA = "foa.select/v1"  # select.json, and select.npz's metadata
DETECT_SCHEMA = "foa.detect/v1"
TASK_MODEL_SCHEMA = "foa.task_model/v1"


def stage_dir(out: Path, name: str) -> Path:
    """OUT/NAME/: where a recording's artifacts live."""
    return out / name


def read_json(path: Path, schema: str) -> dict[str, Any]:
    """A JSON artifact of ``schema``; refuses another major version."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ArtifactError(f"{path}: missing; run the stage that writes it first (or foa run)") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ArtifactError(f"{path}: not valid JSON ({err}); delete it and rerun the stage") from err
    _check_schema(path, str(doc.get("schema", "")) if isinstance(doc, dict) else "", schema)
    result: dict[str, Any] = doc
    return result


def _check_schema(path: Path, found: str, schema: str) -> None:
    """Refuse an artifact of another schema, or of another major version of this one."""
    if found.rsplit("/", 1)[0] != schema.rsplit("/", 1)[0] or found.split("/v")[-1].split(".")[0] != schema.split("/v")[-1].split(".")[0]:
        raise ArtifactError(f"{path}: schema {found!r}, this foa reads {schema!r}; rerun the stage with --force")


def write_npz(path: Path, arrays: dict[str, Any]) -> None:
    """A deterministic .npz (fixed zip timestamps), written atomically."""
    import io

    import numpy as np

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name in sorted(arrays):
            member = io.BytesIO()
            np.lib.format.write_array(member, np.asarray(arrays[name]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, member.getvalue())
    write_atomic(path, buf.getvalue())


def read_npz(path: Path, schema: str = "") -> dict[str, Any]:
    """Every array of an .npz artifact; with ``schema``, its ``meta`` must name that schema's major version."""
    import numpy as np

    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise ArtifactError(f"{path}: missing; run the stage that writes it first (or foa run)") from None
    except (OSError, ValueError, zipfile.BadZipFile) as err:
        raise ArtifactError(f"{path}: not a readable .npz ({err}); delete it and rerun the stage") from err
    if schema:
        try:
            meta = json.loads(str(arrays["meta"]))
        except (KeyError, ValueError):
            raise ArtifactError(f"{path}: no metadata (schema, foa version, inputs); rerun the stage with --force") from None
        _check_schema(path, str(meta.get("schema", "")) if isinstance(meta, dict) else "", schema)
    return arrays


def npz_meta(arrays: dict[str, Any]) -> dict[str, Any]:
    """The metadata of an .npz artifact read with :func:`read_npz` (schema, foa version, inputs hash...)."""
    meta = json.loads(str(arrays["meta"]))
    return meta if isinstance(meta, dict) else {}


def digest(*parts: Any) -> str:
    """sha256 (16 hex digits) of JSON-serialisable parts: keys a stage's cache."""
    import hashlib

    text = json.dumps(parts, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]
