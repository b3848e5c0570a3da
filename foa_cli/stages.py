"""Stage runners: read a recording and earlier artifacts, call a stage, write its artifact.

The stages' cores (parse.py, select.py, detect.py, encode.py) take and return
typed data; this module does their I/O.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Optional

from foa_cli import __version__, artifacts
from foa_cli.config import Config
from foa_cli.errors import NoTargetError, UsageError
from foa_cli.parse import LanguageParser, ParseResult
from foa_cli.recording.reader import Recording


def parse_document(result: ParseResult, cfg: Config, **extra: Any) -> dict[str, Any]:
    """parse.json's content: the same on stdout and on disk."""
    doc = result.to_dict()
    head = {"schema": doc.pop("schema"), "foa_version": __version__, "config_sha256": cfg.digest("parse")}
    return {**head, **extra, **doc}


def parse_text(lp: LanguageParser, cfg: Config, text: str) -> dict[str, Any]:
    """The parse of one instruction as its JSON document."""
    return parse_document(lp.parse(text), cfg)


def parse_lines(lp: LanguageParser, cfg: Config, path: Path) -> Iterator[str]:
    """JSON Lines: one parse per non-empty line of ``path``, the model loaded once."""
    try:
        lines = [line.strip() for line in path.read_text(encoding="utf-8").splitlines()]
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except UnicodeDecodeError as err:
        raise UsageError(f"{path}: not UTF-8 text ({err.reason}); give one instruction a line") from err
    texts = [line for line in lines if line]
    for start in range(0, len(texts), 512):
        for result in lp.parse_many(texts[start:start + 512]):
            yield json.dumps(parse_document(result, cfg), ensure_ascii=False)


def parse_recording(lp: LanguageParser, cfg: Config, recording: Path, out: Path, text: Optional[str]) -> tuple[Path, dict[str, Any]]:
    """Parse the recording's transcript (or ``text``) into OUT/NAME/parse.json."""
    rec = Recording(recording, cfg.recording)
    source = "--text"
    if text is None:
        text, source = rec.transcript(), "transcript"
        if text is None:
            raise NoTargetError(f"{recording}: no transcript ({cfg.recording.topics.transcript} is missing or empty); "
                                'give the instruction with --text "..."')
    doc = parse_document(lp.parse(text), cfg, recording=rec.name, source=source)
    path = artifacts.stage_dir(out, rec.name) / artifacts.PARSE_JSON
    artifacts.write_atomic(path, (json.dumps(doc, indent=2, ensure_ascii=False) + "\n").encode())
    return path, doc
