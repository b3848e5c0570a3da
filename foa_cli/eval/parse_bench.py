"""Accuracy of the language parser on labelled instructions, field by field."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

from foa_cli.errors import UsageError
from foa_cli.stages.parse.parser import LanguageParser, ParseResult, Step


@dataclass(frozen=True)
class Labelled:
    """One instruction with what the parser should find (accept: names allowed for the target)."""

    text: str
    verbs: Optional[list[str]]
    accept: Optional[list[str]]  # [] means no target
    color: Union[None, str, list[str], bool] = False  # False: not labelled
    steps: Optional[list[tuple[str, list[str]]]] = None  # each step's task type and the names allowed for its object
    step_types: Optional[frozenset[str]] = None  # the task types the set labels (None: every type)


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


def load_steps(path: Path, step_types: Optional[frozenset[str]] = None) -> list[Labelled]:
    """Instructions of several steps (JSONL: text, steps of type and accept), each step by the names allowed for its
    object; ``step_types``: the types the set labels, when it labels only some."""
    items = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip():
            row = json.loads(line)
            items.append(Labelled(row["text"], None, None, steps=[(st["type"], [a.lower() for a in st["accept"]])
                                                                  for st in row["steps"]], step_types=step_types))
    return items


def load_alfred_steps(path: Path) -> list[Labelled]:
    """ALFRED step-by-step instructions: only their pickups and puts are labelled (an opened cabinet is neither right
    nor wrong there)."""
    return load_steps(path, frozenset({"pick-place"}))


def _labelled_steps(result: ParseResult, item: Labelled) -> list[Step]:
    return [st for st in result.steps if item.step_types is None or st.type in item.step_types]


def _step_hits(result: ParseResult, item: Labelled) -> list[bool]:
    """Whether each labelled step is the parser's step at the same place (type, and object name or head noun), of
    the parser's steps of the types the set labels."""
    assert item.steps is not None
    steps, got = item.steps, _labelled_steps(result, item)
    hits = []
    for k, (kind, accept) in enumerate(steps):
        st = got[k] if k < len(got) else None
        hits.append(st is not None and st.type == kind and (st.object.name in accept or st.object.name.split()[-1] in accept))
    return hits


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
        if item.steps is not None:
            hits = _step_hits(res, item)
            out.labelled["step"] = out.labelled.get("step", 0) + len(hits)
            out.correct["step"] = out.correct.get("step", 0) + sum(hits)
            checks["steps (whole list)"] = all(hits) and len(_labelled_steps(res, item)) == len(item.steps)
        for name, ok in checks.items():
            out.labelled[name] = out.labelled.get(name, 0) + 1
            out.correct[name] = out.correct.get(name, 0) + int(ok)
        if not all(checks.values()):
            out.misses.append({"text": item.text, "got": res.to_dict(), "failed": [k for k, v in checks.items() if not v]})
    return out
