"""The parse stage's I/O: parse.json from the transcript (or --text), and JSON Lines for a file of instructions."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, Optional

from foa_cli import __version__, artifacts, pipeline
from foa_cli.config import Config
from foa_cli.errors import NoTargetError, UsageError
from foa_cli.stages.parse.parser import LanguageParser, ParseResult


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


def parse_recording(make_parser: Callable[[], LanguageParser], backend: str, cfg: Config, recording: Path, out: Path,
                    text: Optional[str], force: bool = False) -> tuple[Path, dict[str, Any], bool]:
    """Parse the recording's transcript (or ``text``) into OUT/NAME/parse.json.

    Returns the path, the document, and whether it was rerun (False: cached).
    """
    rec = pipeline.shared_recording(recording, cfg)
    source = "--text"
    if text is None:
        text, source = rec.transcript(), "transcript"
        if text is None:
            raise NoTargetError(f"{recording}: no transcript ({cfg.recording.topics.transcript} is missing or empty); "
                                'give the instruction with --text "..."')
    key = artifacts.digest("parse", __version__, text, backend, dataclasses.asdict(cfg.parse))
    folder = artifacts.stage_dir(out, rec.name)
    path = folder / artifacts.PARSE_JSON
    if pipeline.fresh(folder, "parse", key, force):
        return path, artifacts.read_json(path, artifacts.PARSE_SCHEMA), False
    doc = parse_document(make_parser().parse(text), cfg, recording=rec.name, source=source, inputs_sha256=key)
    artifacts.write_atomic(path, (json.dumps(doc, indent=2, ensure_ascii=False) + "\n").encode())
    pipeline.record(folder, "parse", key, (artifacts.PARSE_JSON,), config_sha256=cfg.digest("parse"))
    return path, doc, True
