"""The language parser: what real speech brings, the knowledge base, accuracy, the CLI."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any, Union

import pytest

from foa_cli.config import Config
from foa_cli.errors import ParserError
from foa_cli.eval.parse_bench import load_alfred, load_tsv, score
from foa_cli.stages.parse.backends import SpacyBackend, StanzaBackend, load_backend, stanza_available
from foa_cli.stages.parse.parser import LanguageParser
from tests.conftest import ROOT, SAMPLES, SHARED, needs_shared
from tests.test_cli import run

ALFRED = SHARED / "instructions" / "alfred_valid_seen_goals.jsonl"
LABELLED = ROOT / "tests" / "data" / "instructions.tsv"
Color = Union[None, str, list[str]]


@pytest.fixture(scope="module")
def lp(cfg: Config) -> LanguageParser:
    return LanguageParser(SpacyBackend(), cfg.parse)


@pytest.mark.parametrize(("text", "verbs", "name", "color"), [
    ("Pick up a red cup and place it on the shelf.", ["pick", "place"], "cup", "red"),
    ("pick the cup up", ["pick"], "cup", None),
    ("Put down the green bottle.", ["put"], "bottle", "green"),
    ("Pick up and place the yellow cup.", ["pick", "place"], "cup", "yellow"),
    ("Now pick up the cup. Then place it on the shelf.", ["pick", "place"], "cup", None),
    ("Could you pick up the blue bowl?", ["pick"], "bowl", "blue"),
    ("Okay, so, um, take the white mug.", ["take"], "mug", "white"),
    ("PICK UP THE RED CUP AND PUT IT ON THE SHELF", ["pick", "put"], "cup", "red"),
    ("pick up the red cup and put it on the shelf", ["pick", "put"], "cup", "red"),
    ("Grab the chips can.", ["grab"], "chips can", None),
    ("Put the potted meat can in the box.", ["put"], "potted meat can", None),
    ("Move the cracker box.", ["move"], "cracker box", None),
    ("Pick up the bleach cleanser.", ["pick"], "bleach cleanser", None),
    ("Put two sets of keys on the couch.", ["put"], "key", None),
    ("Grab a piece of banana.", ["grab"], "banana", None),
    ("Grab the red mug", ["grab"], "mug", "red"),
    ("Take the cup that is red.", ["take"], "cup", "red"),
    ("Pick up the yellow cup, not the blue one.", ["pick"], "cup", "yellow"),
    ("Pick up the yellow and white mug.", ["pick"], "mug", ["yellow", "white"]),
    ("Take the orange juice.", ["take"], "orange juice", None),
    ("Cook an apple and put it in the fridge.", ["cook", "put"], "apple", None),
    ("Place book on right bedside table", ["place"], "book", None),
    ("Give me the blue cup.", ["give"], "cup", "blue"),
])
def test_real_speech(lp: LanguageParser, text: str, verbs: list[str], name: str, color: Color) -> None:
    result = lp.parse(text)
    assert result.verbs == verbs
    assert result.target is not None and result.target.name == name
    assert result.target.attributes.get("color") == color


def test_no_instruction_has_no_target(lp: LanguageParser) -> None:
    result = lp.parse("Hello, how are you?")
    assert result.verbs == [] and result.target is None and result.tasks == []


@pytest.mark.parametrize("text", ["Get ready.", "Move closer.", "Pick up slowly."])
def test_a_task_verb_with_an_adjective_or_adverb_names_nothing(lp: LanguageParser, text: str) -> None:
    """The telegraphic reparse ("get ladle") must not make a target of a word that is no noun."""
    assert lp.parse(text).target is None


@pytest.mark.parametrize("text", ["PICK %", "put 42 on the shelf"])
def test_a_symbol_or_a_number_is_no_target(lp: LanguageParser, text: str) -> None:
    """spaCy tags "%" a noun (found by test_hostile's fuzzing); a target is named by a word."""
    assert lp.parse(text).target is None


def test_part_nouns_target_the_whole(lp: LanguageParser) -> None:
    result = lp.parse("Open the door of the fridge.")
    assert result.target is not None and (result.target.name, result.target.part) == ("fridge", "door")
    assert result.tasks[0].type == "rotate-linkage"


@pytest.mark.parametrize(("text", "name"), [("Open the oven door.", "oven"), ("Open the heavy door.", "door"),
                                            ("Close the open door.", "door")])
def test_a_modifier_that_english_has_only_as_a_noun_names_the_whole(lp: LanguageParser, text: str, name: str) -> None:
    """spaCy tags "oven" in "the oven door" an adjective; the lemmatizer's lexicon knows it only as a noun, and
    "heavy" and "open" as adjectives too: those stay modifiers of the door."""
    target = lp.parse(text).target
    assert target is not None and target.name == name, target


def test_an_adjective_heading_an_object_is_named_as_said(lp: LanguageParser) -> None:
    """spaCy tags "cleaner" here an adjective, lemma "clean": named by its lemma, the cleaner's step would split."""
    result = lp.parse("Grab the cleaner, put the cleaner in, close the cabinet.")
    assert [(st.object.name, st.type) for st in result.steps] == [("cleaner", "pick-place"), ("cabinet", "rotate-linkage")]


def test_a_turn_to_the_left_shares_no_object(lp: LanguageParser) -> None:
    """"turn left" is a way of moving, though spaCy reads "left" as the verb leave: it is no rotation of the cleaner."""
    result = lp.parse("Turn left and bring the cleaner to the toilet.")
    assert [(st.object.name, st.type) for st in result.steps] == [("cleaner", "pick-place")]


def test_the_object_refines_the_task(lp: LanguageParser) -> None:
    assert lp.parse("Open the drawer.").tasks[0].type == "slide"
    assert lp.parse("Open the microwave.").tasks[0].type == "rotate-linkage"
    assert [t.type for t in lp.parse("Pick up the cup and put it down.").tasks] == ["pick-place", "pick-place"]


def test_position_and_size(lp: LanguageParser) -> None:
    left = lp.parse("Pick up the cup on the left and put it on the right.").target
    assert left is not None and left.attributes == {"position": "left"}
    small = lp.parse("Grab the small red bowl.").target
    assert small is not None and small.attributes == {"color": "red", "size": "small"}


def test_one_with_nothing_before_names_no_object_by_its_colour(lp: LanguageParser) -> None:
    assert lp.parse("Put the red one on the shelf.").target is None  # the red what: nothing said names it


def test_material_is_an_attribute_not_the_name(lp: LanguageParser) -> None:
    knife = lp.parse("Put a large metal knife in the sink.").target
    assert knife is not None and knife.name == "knife" and knife.attributes == {"size": "large", "material": "metal"}


@pytest.mark.parametrize(("text", "verbs", "name"), [
    ("Places keys on a couch", ["place"], "key"),  # a caption's third person: the verb, not a noun
    ("Putting two bars of soap in the trash can", ["put"], "soap"),  # a gerund opening the sentence
    ("wash the pink bar, put the pink bar in the cabinet", ["wash", "put"], "bar"),  # a quantity noun alone is itself
    ("Put an empty toilet paper roll on a toilet paper holder.", ["put"], "toilet paper"),  # a roll of it
    ("Slice a potato with a knife in order to throw it away.", ["throw"], "potato"),  # purpose, and what "it" is
    ("Go to the shelf in order to put the red cup on it.", ["put"], "cup"),
    ("get ladle, wash it, return it to wooden table", ["get", "wash", "return"], "ladle"),  # articles dropped
    ("pick up mug, put in microwave", ["pick", "put"], "mug"),
    ("Place remote one and two on the sofa seat.", ["place"], "remote"),  # "one" a numeral, not a pronoun
])
def test_forms_that_people_write(lp: LanguageParser, text: str, verbs: list[str], name: str) -> None:
    result = lp.parse(text)
    assert result.verbs == verbs and result.target is not None and result.target.name == name, result


@pytest.mark.parametrize(("text", "verb", "name"), [
    ("Hang the towel on the rack.", "hang", "towel"),
    ("Shove the plate into the oven.", "shove", "plate"),
    ("Transport the apple to the counter.", "transport", "apple"),
    ("Slot the knife into the drawer.", "slot", "knife"),  # a tagger reads the bare imperative as a noun
    ("Plcae a mug on the table.", "plcae", "mug"),  # a task verb misspelt is a verb still
    ("Move and empty box and newspaper to the TV stand", "move", "box"),  # the object coordinated with the verb
])
def test_a_verb_not_in_the_knowledge_base_moves_its_object_when_its_clause_says_where_to(
        lp: LanguageParser, text: str, verb: str, name: str) -> None:
    result = lp.parse(text)
    assert result.verbs == [verb] and [(st.object.name, st.type) for st in result.steps] == [(name, "pick-place")], result


@pytest.mark.parametrize("text", ["Face the counter on the right.", "Look at the mug on the table.", "Walk to the sink.",
                                  "The cup is on the table.", "Turn around and face the sink on the left side."])
def test_where_to_look_or_stand_is_no_manipulation(lp: LanguageParser, text: str) -> None:
    assert lp.parse(text).steps == []


def test_beside_a_task_verb_a_verb_with_an_object_and_a_place_is_no_step(lp: LanguageParser) -> None:
    result = lp.parse("Turn left, face the towel on the wall. Grab the towel on the wall. Put the towel in the sink.")
    assert [(st.object.name, st.type) for st in result.steps] == [("towel", "pick-place")]


def test_the_knowledge_base_is_the_config(cfg: Config) -> None:
    kb = dataclasses.replace(cfg.parse, verbs={**cfg.parse.verbs, "wipe": "wipe"})
    result = LanguageParser(SpacyBackend(), kb).parse("Wipe the table.")
    assert result.verbs == ["wipe"] and result.tasks[0].type == "wipe"
    bare = dataclasses.replace(cfg.parse, verbs={"pick": "pick-place"})
    assert LanguageParser(SpacyBackend(), bare).parse("Put the cup down.").verbs == []


def test_accuracy_on_our_labelled_set(lp: LanguageParser) -> None:
    items = load_tsv(LABELLED)
    assert len(items) >= 200
    result = score(lp, items)
    assert result.accuracy("target") >= 0.97, result.misses
    assert result.accuracy("color") >= 0.97, result.misses
    assert result.accuracy("verbs") >= 0.95, result.misses


@needs_shared
def test_accuracy_on_alfred(lp: LanguageParser) -> None:
    items = load_alfred(ALFRED)
    assert len(items) == 555
    assert score(lp, items).accuracy("target") >= 0.97


def test_stanza_without_models_says_how_to_install(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("STANZA_RESOURCES_DIR", str(tmp_path))
    with pytest.raises(ParserError, match=r"stanza\.download\('en'\)"):
        load_backend("stanza")
    assert load_backend("auto").info.backend == "spacy"


@pytest.mark.skipif(not stanza_available(), reason="stanza's English models are not installed (they come from a model hub this machine cannot reach)")
def test_stanza_and_spacy_agree_on_the_samples(cfg: Config, lp: LanguageParser) -> None:
    st = LanguageParser(StanzaBackend(), cfg.parse)
    texts = [line.split("\t")[0] for line in LABELLED.read_text().splitlines()[1:40]]
    for a, b in zip(lp.parse_many(texts), st.parse_many(texts)):
        assert (a.verbs, a.target) == (b.verbs, b.target), a.text


def _json(out: str) -> Any:
    return json.loads(out)


def test_cli_text_prints_json(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, out, _ = run(capsys, monkeypatch, "parse", "--text", "Pick up a red cup and place it on the shelf.")
    doc = _json(out)
    assert code == 0 and doc["schema"] == "foa.parse/v1"
    assert doc["verbs"] == ["pick", "place"] and doc["target"] == {"name": "cup", "attributes": {"color": "red"}}
    assert doc["parser"]["backend"] == "spacy" and doc["tasks"][1] == {"verb": "place", "object": doc["target"], "type": "pick-place"}
    code, out, _ = run(capsys, monkeypatch, "parse", "--text", "Hello, how are you?")
    assert code == 0 and _json(out)["target"] is None


def test_cli_from_file_is_json_lines(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    src = tmp_path / "lines.txt"
    src.write_text("Pick up the cup.\n\nOpen the fridge.\nHello.\n")
    code, out, _ = run(capsys, monkeypatch, "parse", "--from-file", str(src))
    docs = [json.loads(line) for line in out.splitlines()]
    assert code == 0 and [d["text"] for d in docs] == ["Pick up the cup.", "Open the fridge.", "Hello."]


def test_cli_recording_writes_parse_json(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    code, _, err = run(capsys, monkeypatch, "parse", str(SAMPLES / "pick-place-spatial.mcap"), "-o", str(tmp_path))
    assert code == 0, err
    doc = json.loads((tmp_path / "pick-place-spatial" / "parse.json").read_text())
    truth = json.loads((SAMPLES / "pick-place-spatial.truth.json").read_text())
    assert doc["source"] == "transcript" and doc["text"] == truth["instruction"]
    assert doc["target"]["name"] == truth["target"]["class_id"]
    assert doc["target"]["attributes"].get("color") == truth["target"]["color"]


def test_cli_recording_without_transcript(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    raw = str(SAMPLES / "pick-place-raw.mcap")
    code, _, err = run(capsys, monkeypatch, "parse", raw, "-o", str(tmp_path))
    assert code == 5 and "--text" in err and err.count("\n") == 1
    code, _, err = run(capsys, monkeypatch, "parse", raw, "-o", str(tmp_path), "--text", "Grab the blue cup.")
    assert code == 0
    doc = json.loads((tmp_path / "pick-place-raw" / "parse.json").read_text())
    assert doc["source"] == "--text" and doc["target"]["attributes"] == {"color": "blue"}


def test_cli_stanza_missing_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("STANZA_RESOURCES_DIR", str(tmp_path))
    code, _, err = run(capsys, monkeypatch, "parse", "--parser", "stanza", "--text", "Pick up the cup.")
    assert code == 4 and "stanza.download('en')" in err and err.count("\n") == 1
