"""Accuracy of the language parser on labelled instructions, field by field."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

from foa_cli.errors import UsageError
from foa_cli.stages.parse.parser import LanguageParser, ParseResult


@dataclass(frozen=True)
class Labelled:
    """One instruction with what the parser should find (accept: names allowed for the target)."""

    text: str
    verbs: Optional[list[str]]
    accept: Optional[list[str]]  # [] means no target
    color: Union[None, str, list[str], bool] = False  # False: not labelled


@dataclass
class Score:
    """Counts per field and the misses, for a report."""

    total: int = 0
    correct: dict[str, int] = field(default_factory=dict)
    labelled: dict[str, int] = field(default_factory=dict)
    misses: list[dict[str, Any]] = field(default_factory=list)

    def accuracy(self, name: str) -> float:
        return self.correct.get(name, 0) / max(self.labelled.get(name, 0), 1)


def _none_or_list(cell: str) -> Optional[list[str]]:
    return [] if cell == "-" else [c.strip() for c in cell.split(",")]


def load_tsv(path: Path) -> list[Labelled]:
    """tests/data/instructions.tsv: text, verbs, target, color ("-" for none)."""
    items = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        cells = line.split("\t")
        if len(cells) != 4:
            raise UsageError(f"{path}: expected 4 tab-separated columns in {line!r}")
        text, verbs, target, color = cells
        colors = _none_or_list(color) or []
        items.append(Labelled(text, _none_or_list(verbs), _none_or_list(target),
                              None if not colors else colors[0] if len(colors) == 1 else colors))
    return items


def load_alfred(path: Path) -> list[Labelled]:
    """ALFRED goals: only the target is labelled, by the names a person may use."""
    items = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip():
            row = json.loads(line)
            items.append(Labelled(row["text"], None, [a.lower() for a in row["accept"]]))
    return items


def _target_ok(result: ParseResult, accept: list[str], head: bool) -> bool:
    """The name is accepted; with ``head``, its head noun may be accepted instead."""
    if not accept:
        return result.target is None
    if result.target is None:
        return False
    name = result.target.name
    return name in accept or (head and name.split()[-1] in accept)


def score(parser: LanguageParser, items: list[Labelled]) -> Score:
    """Parse every item once and count what each field got right."""
    results = parser.parse_many([it.text for it in items])
    out = Score(total=len(items))
    for item, res in zip(items, results):
        checks: dict[str, bool] = {}
        if item.verbs is not None:
            checks["verbs"] = res.verbs == item.verbs
        if item.accept is not None:
            checks["target"] = _target_ok(res, item.accept, head=False)
            checks["target (head noun)"] = _target_ok(res, item.accept, head=True)
        if item.color is not False:
            got = res.target.attributes.get("color") if res.target else None
            checks["color"] = got == item.color
        for name, ok in checks.items():
            out.labelled[name] = out.labelled.get(name, 0) + 1
            out.correct[name] = out.correct.get(name, 0) + int(ok)
        if not all(checks.values()):
            out.misses.append({"text": item.text, "got": res.to_dict(), "failed": [k for k, v in checks.items() if not v]})
    return out
