"""Artifact paths, schemas and atomic writes: the one place that knows them."""

from __future__ import annotations

import json
import os
import tempfile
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
        os.replace(tmp, path)
    except OSError as err:
        Path(tmp).unlink(missing_ok=True)
        raise ArtifactError(f"{path}: cannot write ({err.strerror})") from err


def write_json(path: Path, schema: str, payload: dict[str, Any], config_digest: str = "") -> None:
    """A versioned JSON artifact: schema, foa version and config hash first."""
    doc = {"schema": schema, "foa_version": __version__}
    if config_digest:
        doc["config_sha256"] = config_digest
    doc.update(payload)
    write_atomic(path, (json.dumps(doc, indent=2, sort_keys=False, ensure_ascii=False) + "\n").encode())
