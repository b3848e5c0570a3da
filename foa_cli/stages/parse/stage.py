"""The parse stage's I/O: parse.json from the transcript (or --text), and JSON Lines for a file of instructions."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

from foa_cli import __version__, artifacts, pipeline
from foa_cli.config import Config
from foa_cli.errors import NoTargetError, UsageError
from foa_cli.stages.parse.parser import LanguageParser, ParseResult, Target


@dataclass(frozen=True)
class Parsed:
    """parse.json: the parse of one instruction, with what made it (the recording and its inputs' hash, when any)."""

    result: ParseResult
    config_sha256: str
    recording: Optional[str] = None  # the next three: only for a recording's parse.json
    source: Optional[str] = None  # transcript | --text
    inputs_sha256: Optional[str] = None
    foa_version: str = __version__
    said_t: Optional[tuple[Optional[float], ...]] = None  # per step: when the message that says it was logged (s)

    @property
    def target(self) -> Optional[Target]:
        return self.result.target

    def to_doc(self) -> dict[str, Any]:
        """The document: the same on stdout (foa parse --text) and on disk."""
        doc = self.result.to_dict()
        if self.said_t is not None:
            for step, t in zip(doc["steps"], self.said_t):
                step["said_t"] = t
        head: dict[str, Any] = {"schema": doc.pop("schema"), "foa_version": self.foa_version, "config_sha256": self.config_sha256}
        if self.recording is not None:
            head.update(recording=self.recording, source=self.source, inputs_sha256=self.inputs_sha256)
        return {**head, **doc}

    @classmethod
    def from_doc(cls, doc: dict[str, Any]) -> Parsed:
        steps = doc.get("steps") or []
        said = tuple(st.get("said_t") for st in steps) if any("said_t" in st for st in steps) else None
        return cls(ParseResult.from_dict(doc), str(doc.get("config_sha256", "")), doc.get("recording"), doc.get("source"),
                   doc.get("inputs_sha256"), str(doc.get("foa_version", "")), said)


def parse_document(result: ParseResult, cfg: Config) -> dict[str, Any]:
    """The document of one instruction's parse, outside any recording (foa parse --text, --from-file)."""
    return Parsed(result, cfg.digest("parse")).to_doc()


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
                    text: Optional[str], force: bool = False) -> tuple[Path, Parsed, bool]:
    """Parse the recording's transcript (or ``text``) into OUT/NAME/parse.json.

    Returns the path, the document, and whether it was rerun (False: cached).
    """
    rec = pipeline.shared_recording(recording, cfg)
    source = "--text"
    messages: list[tuple[int, str]] = []
    if text is None:
        messages, source = rec.transcript_messages(), "transcript"
        text = " ".join(m for _, m in messages) or None
        if text is None:
            raise NoTargetError(f"{recording}: no transcript ({cfg.recording.topics.transcript} is missing or empty); "
                                'give the instruction with --text "..."')
    key = artifacts.digest("parse", __version__, text, [t for t, _ in messages], backend, dataclasses.asdict(cfg.parse))
    folder = artifacts.stage_dir(out, rec.name)
    path = folder / artifacts.PARSE_JSON
    if pipeline.fresh(folder, "parse", key, force):
        return path, read_parsed(folder), False
    lp = make_parser()
    result = lp.parse(text)
    said = _said_when(lp, result, messages, rec.start_ns) if len(messages) > 1 else None
    parsed = Parsed(result, cfg.digest("parse"), rec.name, source, key, said_t=said)
    artifacts.write_atomic(path, (json.dumps(parsed.to_doc(), indent=2, ensure_ascii=False) + "\n").encode())
    pipeline.record(folder, "parse", key, (artifacts.PARSE_JSON,), config_sha256=cfg.digest("parse"))
    return path, parsed, True


def _said_when(lp: LanguageParser, result: ParseResult, messages: list[tuple[int, str]],
               start_ns: int) -> tuple[Optional[float], ...]:
    """When each step was said: the log time (s from the recording's start) of the first message, at or after the
    last step's, whose own parse has the step's first verb; None where no message has it. Each message is parsed
    alone for its verbs only: its pronouns need the messages before it, which the whole transcript's parse has."""
    verbs = [r.verbs for r in lp.parse_many([m for _, m in messages])]
    out: list[Optional[float]] = []
    at = 0
    for step in result.steps:
        k = next((i for i in range(at, len(messages)) if step.verbs[0] in verbs[i]), None)
        if k is None:
            out.append(None)
            continue
        at = k
        out.append(round((messages[k][0] - start_ns) / 1e9, 6))
    return tuple(out)


def read_parsed(folder: Path) -> Parsed:
    """FOLDER/parse.json, checked against its schema."""
    return Parsed.from_doc(artifacts.read_json(folder / artifacts.PARSE_JSON, artifacts.PARSE_SCHEMA))
