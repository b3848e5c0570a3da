"""A demonstration of several steps: the parser's ordered steps, and their accuracy on instructions people wrote."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from foa_cli.config import Config
from foa_cli.eval.parse_bench import load_alfred_steps, load_steps, score
from foa_cli.recording.writer import RecordingWriter
from foa_cli.stages.parse.backends import SpacyBackend
from foa_cli.stages.parse.parser import LanguageParser, Target, TaskCandidate, same_object, steps_of
from tests.conftest import ROOT, SHARED, needs_shared
from tests.test_cli import run

OURS = ROOT / "tests" / "data" / "steps.jsonl"
ALFRED_STEPS = SHARED / "instructions" / "alfred_valid_seen_steps.jsonl"


@pytest.fixture(scope="module")
def lp(cfg: Config) -> LanguageParser:
    return LanguageParser(SpacyBackend(), cfg.parse)


def _c(verb: str, name: str, kind: str = "pick-place", color: str = "") -> TaskCandidate:
    return TaskCandidate(verb, Target(name, {"color": color} if color else {}), kind)


def _steps(*cands: TaskCandidate) -> list[tuple[str, str, tuple[str, ...]]]:
    return [(st.type, st.object.name, st.verbs) for st in steps_of(list(cands))]


def test_taking_up_an_object_again_after_putting_it_down_is_a_new_step() -> None:
    assert _steps(_c("pick", "book"), _c("put", "book"), _c("pick", "book"), _c("put", "book")) == [
        ("pick-place", "book", ("pick", "put")), ("pick-place", "book", ("pick", "put"))]


def test_an_object_is_held_while_a_drawer_is_opened() -> None:
    """Pick up the plate, open the cabinet, put the plate in it, close the cabinet: the put ends the plate's step."""
    assert _steps(_c("pick", "plate"), _c("open", "cabinet", "rotate-linkage"), _c("put", "plate"),
                  _c("close", "cabinet", "rotate-linkage")) == [
        ("pick-place", "plate", ("pick", "put")), ("rotate-linkage", "cabinet", ("open",)),
        ("rotate-linkage", "cabinet", ("close",))]


def test_another_colour_is_another_object() -> None:
    assert len(steps_of([_c("pick", "cup", color="black"), _c("pick", "cup", color="white")])) == 2
    assert len(steps_of([_c("pick", "cup", color="black"), _c("put", "cup")])) == 1


def test_a_shorter_name_may_say_the_same_object() -> None:
    assert same_object("hand towel", "towel") and same_object("remote control", "remote")
    assert not same_object("cup", "plate")


@pytest.mark.parametrize(("text", "steps"), [
    ("Pick up the red cup and put it on the shelf. Then open the fridge.",
     [("pick-place", "cup"), ("rotate-linkage", "fridge")]),
    ("Put the cup on the shelf and open the fridge.", [("pick-place", "cup"), ("rotate-linkage", "fridge")]),
    ("Open the drawer. Put the spoon in. Close it.", [("slide", "drawer"), ("pick-place", "spoon"), ("slide", "drawer")]),
    ("Turn around and walk to the desk. Pick up the book. Turn left and take two steps. Put the book on the bed.",
     [("pick-place", "book")]),
    ("Pick up the black cup. Pick up the white cup.", [("pick-place", "cup"), ("pick-place", "cup")]),
    # "bag" is a quantity noun ("a bag of chips"), but what is closed is the bag itself
    ("Pick up the water bottle and put it into the bag, and then close the bag.",
     [("pick-place", "water bottle"), ("rotate-linkage", "bag")]),
    # gapping: the verb said once for two objects, each with its own place
    ("Put the fork in the drawer and the knife on the board.", [("pick-place", "fork"), ("pick-place", "knife")]),
    ("Put the fork in the drawer and the cabinet.", [("pick-place", "fork")]),  # two places, one object
    # the order done, where a clause says it is not the order said
    ("Before you close the oven, take the tray out.", [("pick-place", "tray"), ("rotate-linkage", "oven")]),
    ("Take the juice out after opening the fridge.", [("rotate-linkage", "fridge"), ("pick-place", "juice")]),
    # messages joined without stops: "after that" is "then", not a clause's "after"
    ("Now I open the microwave After that I take the orange And place it on the other side.",
     [("rotate-linkage", "microwave"), ("pick-place", "orange")]),
    # ... a verb with a subject of its own starts a clause: its object is its own ("take"'s mug), not the fridge
    ("Now I open the fridge After that I take the red mug Put it down here. Then pick up the magenta cup.",
     [("rotate-linkage", "fridge"), ("pick-place", "mug"), ("pick-place", "cup")]),
    ("Open the fridge. Then pick up the red mug Put it down here.",  # red/PROPN amod mug, the mug Put's subject
     [("rotate-linkage", "fridge"), ("pick-place", "mug")]),
    ("Put the apple in the basket, then do the same with the banana.", [("pick-place", "apple"), ("pick-place", "banana")]),
    ("Move the green bottle to the left and then the blue bottle to the right.",
     [("pick-place", "bottle"), ("pick-place", "bottle")]),  # the verb left out, the place said
    ("Pick up the cup. The red one.", [("pick-place", "cup")]),  # no place: it names the object, no second step
    ("Pick up the cup. The one on the left.", [("pick-place", "cup")]),  # where it is, not where it goes
])
def test_the_parser_lists_the_steps_in_order(lp: LanguageParser, text: str, steps: list[tuple[str, str]]) -> None:
    got = lp.parse(text)
    assert [(st.type, st.object.name) for st in got.steps] == steps
    assert got.to_dict()["steps"][0]["object"]["name"] == steps[0][1]
    assert got.target is not None and got.target.name == steps[0][1]  # the first step's, in time


def test_accuracy_on_our_instructions_of_several_steps(lp: LanguageParser) -> None:
    """tests/data/steps.jsonl: 117 instructions of ours, mixing pick-place, opening and closing, a twelfth said one
    message at a time."""
    items = load_steps(OURS)
    assert len(items) >= 100
    result = score(lp, items)
    assert result.accuracy("steps (whole list)") >= 0.90, result.misses
    assert result.accuracy("step") >= 0.95


@needs_shared
def test_accuracy_on_alfreds_step_by_step_instructions(lp: LanguageParser) -> None:
    """ALFRED valid_seen: 299 instructions written by people, walking included; its pick-place steps in order."""
    items = load_alfred_steps(ALFRED_STEPS)
    assert len(items) == 299
    result = score(lp, items)
    assert result.accuracy("steps (whole list)") >= 0.90 and result.accuracy("step") >= 0.95


def test_each_step_keeps_when_its_message_was_said(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """A transcript said one message at a time: the steps come from the whole (the pronoun in the second message
    is the first's cup), and each step keeps the log time of the message that says it."""
    rec = tmp_path / "said.mcap"
    with RecordingWriter(rec) as w:
        for t, text in ((0.0, "Pick up the red cup."), (2.5, "Put it on the shelf."), (6.0, "Now open the fridge.")):
            w.write("/transcript", "std_msgs/String", {"data": text}, int(t * 1e9))
    code, _, err = run(capsys, monkeypatch, "parse", str(rec), "-o", str(tmp_path / "out"))
    assert code == 0, err
    doc = json.loads((tmp_path / "out" / "said" / "parse.json").read_text())
    assert [(st["type"], st["object"]["name"], st["said_t"]) for st in doc["steps"]] == [
        ("pick-place", "cup", 0.0), ("rotate-linkage", "fridge", 6.0)]
