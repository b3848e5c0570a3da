"""The language parser (paper III-B-1): task-candidate, target-name and attribute FoA.

From the transcribed instruction it finds the task-related verbs (the
task-candidate FoA), the accusative object of those verbs (the target-name
FoA) and that object's colour (the attribute FoA), on the dependency tree of a
real parser. Beyond the paper it resolves pronouns, coordination, phrasal
verbs, quantity and part nouns, relative clauses and contrast, and reads size
and position when they are said.
"""

from __future__ import annotations

import re
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Any, Optional, Union

from foa_cli.config import ParseConfig
from foa_cli.stages.parse.backends import Backend, ParserInfo, Token, describe
from foa_cli.stages.select import COLOR_LABELS  # the attribute FoA says only the colours select measures

SCHEMA = "foa.parse/v1"
_REFERRING = {"it", "them", "this", "that", "these", "those"}
# Verbs whose prepositional phrase says where the object is now, not where it goes.
_ACQUIRE = {"pick", "lift", "grab", "grasp", "take", "get", "fetch", "open", "close", "shut", "rotate", "turn",
            "pull", "push", "slide"}
SIZES = {"small": "small", "little": "small", "tiny": "small", "smaller": "small", "smallest": "small",
         "big": "large", "large": "large", "huge": "large", "bigger": "large", "biggest": "large",
         "larger": "large", "largest": "large", "tall": "tall", "taller": "tall", "tallest": "tall",
         "short": "short", "shorter": "short", "shortest": "short"}
POSITIONS = {"left": "left", "leftmost": "left", "right": "right", "rightmost": "right", "middle": "middle",
             "center": "middle", "centre": "middle", "central": "middle", "front": "front", "back": "back",
             "rear": "back", "nearest": "near", "closest": "near", "near": "near", "farthest": "far",
             "furthest": "far", "far": "far"}
# What an object is made of: an attribute, not part of its name ("a metal knife" is a knife).
MATERIALS = {"metal": "metal", "metallic": "metal", "steel": "metal", "iron": "metal", "aluminium": "metal",
             "aluminum": "metal", "glass": "glass", "plastic": "plastic", "wooden": "wood", "wood": "wood",
             "ceramic": "ceramic", "porcelain": "ceramic", "leather": "leather", "rubber": "rubber",
             "cardboard": "cardboard", "stone": "stone"}
_PLACEHOLDER = "cup"
_PLURALIA = {"scissors", "tongs", "pliers", "tweezers", "pants", "jeans", "trousers", "binoculars", "shorts"}
# A verb in these relations describes a noun ("a washed plate") or a clause, not an instruction.
_NOT_INSTRUCTED = {"amod", "acl", "acl:relcl", "compound", "nmod", "nsubj", "csubj"}
_CLAUSE_BOUNDARY = {"VERB", "ADP", "SCONJ", "CCONJ", "PUNCT"}
_DIRECTIONS = {"left", "right", "around", "back", "backward", "backwards", "forward", "forwards", "round"}
# Where an object goes: the caused-motion construction (Goldberg 1995), a verb with an object and one of these
# phrases, moves the object, whichever the verb ("organize the bars of soap on the tank", "hang the towel on the rack");
# two of them after one verb may each have their object (gapping: "the fork in the drawer and the knife on the board").
_GOALS = {"on", "onto", "in", "into", "inside", "to", "under", "underneath", "beneath", "beside", "atop", "behind"}


def _attribute(word: str) -> bool:
    """Whether ``word`` says a colour, size, position or material: an attribute, never an object's name."""
    return word in COLOR_LABELS or word in SIZES or word in POSITIONS or word in MATERIALS


@dataclass(frozen=True)
class Target:
    """The target-name FoA with its attribute FoA."""

    name: str
    attributes: dict[str, Union[str, list[str]]] = field(default_factory=dict)
    part: Optional[str] = None

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self.name, "attributes": dict(self.attributes)}
        if self.part:
            out["part"] = self.part
        return out

    @classmethod
    def from_dict(cls, doc: dict[str, Any]) -> Target:
        return cls(str(doc["name"]), dict(doc.get("attributes") or {}), doc.get("part"))


@dataclass(frozen=True)
class TaskCandidate:
    """One task-related verb, its object, and the task type the knowledge base gives."""

    verb: str
    object: Optional[Target]
    type: str


@dataclass(frozen=True)
class Step:
    """One manipulation of the instruction: the verbs that say it, its task type and its object."""

    verbs: tuple[str, ...]
    type: str
    object: Target

    def to_dict(self) -> dict[str, Any]:
        return {"verbs": list(self.verbs), "type": self.type, "object": self.object.to_dict()}


# What a pick-place verb says of the manipulation: the object taken up, or put down (the rest say both: move, bring).
_TAKE = {"pick", "lift", "grab", "grasp", "take", "get", "fetch"}
_CLOSE = {"close", "shut"}
_PUT = {"place", "put", "set", "drop", "lay", "release", "deposit", "position", "stick", "return", "throw", "toss"}


def same_object(a: str, b: str) -> bool:
    """Whether two names may say one object: equal, or one the other with words left out at either end
    ("the hand towel ... the towel", "the remote control ... the remote")."""
    if a == b:
        return True
    short, long = sorted((a.split(), b.split()), key=len)
    return short == long[len(long) - len(short):] or short == long[:len(short)]


def _continues(step: Step, t: TaskCandidate) -> bool:
    """Whether candidate ``t`` may go on with ``step``: the same task type and object, not another colour of it
    ("the black cup ... the white cup"), and, for a door or a drawer, the same way (opening, then closing it is
    two steps)."""
    assert t.object is not None
    if step.type != t.type or not same_object(step.object.name, t.object.name):
        return False
    a, b = step.object.attributes.get("color"), t.object.attributes.get("color")
    if a and b and a != b:
        return False
    return t.type == "pick-place" or (t.verb in _CLOSE) == (step.verbs[-1] in _CLOSE)


def steps_of(tasks: list[TaskCandidate]) -> list[Step]:
    """The manipulations, in the order they begin: task candidates with an object, grouped.

    A candidate joins the step before it when it has the same task type and
    object, unless that step has already put its object down and this one takes
    an object up: "pick up a book, put it on the bed, pick up the other book"
    is two steps of one name. An object taken up and not yet put down is held
    across other steps: in "pick up the plate, open the cabinet, put the plate
    in it" the put ends the plate's step. A verb without an object ("turn
    around") is no manipulation.
    """
    out: list[Step] = []
    moved: list[bool] = []  # per step: whether a verb has put it down or moved it ("carry it to the tub")
    put: list[bool] = []  # per step: whether a verb has put it down
    for t in tasks:
        if t.object is None:
            continue
        takes = t.verb not in _PUT
        at: Optional[int] = None
        if out and _continues(out[-1], t) and not (t.type == "pick-place" and moved[-1] and t.verb in _TAKE):
            at = len(out) - 1
        elif t.type == "pick-place" and t.verb not in _TAKE:  # a put or a carry: of the object still held, if it
            held = [k for k, st in enumerate(out) if st.type == "pick-place" and not put[k]]  # is this one
            if held and _continues(out[held[-1]], t):
                at = held[-1]
        if at is None:
            out.append(Step((t.verb,), t.type, t.object))
            moved.append(t.verb not in _TAKE)
            put.append(not takes)
            continue
        last = out[at]
        attrs = {**t.object.attributes, **last.object.attributes}  # what was said first stands
        out[at] = Step((*last.verbs, t.verb), last.type, Target(last.object.name, attrs, last.object.part))
        moved[at] = moved[at] or t.verb not in _TAKE
        put[at] = put[at] or not takes
    return out


@dataclass(frozen=True)
class ParseResult:
    """The language parser's output for one instruction."""

    text: str
    verbs: list[str]
    target: Optional[Target]
    tasks: list[TaskCandidate]
    parser: ParserInfo

    @property
    def steps(self) -> list[Step]:
        """The manipulations said, in order (:func:`steps_of`); the target is the first one's object."""
        return steps_of(self.tasks)

    def to_dict(self) -> dict[str, Any]:
        return {
            "schema": SCHEMA, "text": self.text, "verbs": self.verbs,
            "target": self.target.to_dict() if self.target else None,
            "tasks": [{"verb": t.verb, "object": t.object.to_dict() if t.object else None, "type": t.type}
                      for t in self.tasks],
            "steps": [st.to_dict() for st in self.steps],
            "parser": describe(self.parser),
        }

    @classmethod
    def from_dict(cls, doc: dict[str, Any]) -> ParseResult:
        """The result from its document (parse.json without the stage's head)."""
        target = doc.get("target")
        tasks = [TaskCandidate(t["verb"], Target.from_dict(t["object"]) if t.get("object") else None, t["type"])
                 for t in doc.get("tasks") or []]
        info = doc.get("parser") or {}
        return cls(str(doc["text"]), list(doc.get("verbs") or []), Target.from_dict(target) if target else None, tasks,
                   ParserInfo(str(info.get("backend", "")), str(info.get("model", "")), str(info.get("version", ""))))


# -- text preparation ------------------------------------------------------------------
def prepare(text: str, kb: ParseConfig, imperative: bool = False) -> tuple[str, dict[int, str]]:
    """Text as the parser should see it, and the multi-word names by character offset.

    Fillers go; a transcript in capitals is lower-cased (taggers read capitals
    as proper nouns); a sentence that opens with a task verb gets "please"
    before it, so the verb is not tagged a noun; known multi-word names
    become one placeholder noun that the parser cannot split. With
    ``imperative``, every sentence gets "please" before its first word, lower-cased: an
    instruction that no task verb opens may still open with a verb that taggers
    read as a noun ("Slot the knife into the drawer"), or one misspelt ("Plcae a mug").
    """
    out = text.strip()
    if kb.fillers:
        out = re.sub(r"\b(" + "|".join(map(re.escape, kb.fillers)) + r")\b[,.]?\s*", "", out, flags=re.I)
    letters = [c for c in out if c.isalpha()]
    if letters and sum(c.isupper() for c in letters) / len(letters) > 0.7:
        out = out.lower()
    # The sentence's first word, when it is a task verb in any form ("Places keys on a couch", "Putting two bars of
    # soap in the bin": a title's or a caption's way of saying the imperative).
    out = re.sub(r"(^|[.!?;]\s+)([A-Za-z]+)\b",
                 lambda m: f"{m.group(1)}please {v}" if (v := _task_verb(m.group(2), kb))
                 else f"{m.group(1)}please {m.group(2).lower()}" if imperative and m.group(2).lower() != "please" else m.group(0), out)
    names: dict[int, str] = {}
    if kb.names:
        pattern = re.compile(r"\b(" + "|".join(sorted(map(re.escape, kb.names), key=len, reverse=True)) + r")(s?)\b", re.I)
        pieces, pos = [], 0
        for m in pattern.finditer(out):
            pieces.append(out[pos:m.start()])
            offset = sum(len(p) for p in pieces)
            names[offset] = m.group(1).lower()
            pieces.append(_PLACEHOLDER + m.group(2))
            pos = m.end()
        pieces.append(out[pos:])
        out = "".join(pieces)
    return out, names


def _task_verb(word: str, kb: ParseConfig) -> Optional[str]:
    """The task verb that ``word`` is a form of (place, places, placed, placing; put, putting), or None."""
    w = word.lower()
    forms = [w]
    for end, back in (("ing", ""), ("ing", "e"), ("ed", ""), ("ed", "e"), ("es", ""), ("s", ""), ("d", "")):
        if w.endswith(end) and len(w) > len(end) + 1:
            stem = w[: -len(end)]
            forms.append(stem + back)
            if back == "" and end in ("ing", "ed") and len(stem) > 2 and stem[-1] == stem[-2]:
                forms.append(stem[:-1])  # putting, dropped
    return next((f for f in forms if f in kb.verbs), None)


# -- the dependency tree ---------------------------------------------------------------
class Tree:
    """Children and relation helpers over one parsed text, for both schemes."""

    def __init__(self, tokens: list[Token], names: dict[int, str]) -> None:
        self.tokens = tokens
        self.names = {t.i: names[t.idx] for t in tokens if t.idx in names}
        self.kids: dict[int, list[Token]] = defaultdict(list)
        for t in tokens:
            if t.head >= 0:
                self.kids[t.head].append(t)

    def children(self, t: Token, *deps: str) -> list[Token]:
        return [c for c in self.kids[t.i] if not deps or c.dep in deps or c.dep.split(":")[0] in deps]

    def preps(self, t: Token) -> list[tuple[str, Token]]:
        """(preposition, its object) of the phrases attached to ``t``."""
        out = []
        for c in self.kids[t.i]:
            if c.dep == "prep":  # spaCy: head -prep-> of -pobj-> noun
                out += [(c.lower, p) for p in self.children(c, "pobj")]
            elif c.dep.split(":")[0] in ("obl", "nmod"):  # UD: head -obl-> noun -case-> of
                case = self.children(c, "case")
                if case:
                    out.append((case[0].lower, c))
        return out

    def of_object(self, t: Token) -> Optional[Token]:
        return next((p for adp, p in self.preps(t) if adp == "of"), None)


def _object(tree: Tree, kb: ParseConfig, v: Token) -> Optional[Token]:
    """The accusative object of verb ``v``, shared across coordinated verbs. A verb that a direction completes
    ("turn left and carry the cup", "turn around to face the sink") is a way of moving: its own object only."""
    objs = [c for c in tree.children(v, "obj") if c.lower != "please"]
    if objs:
        return objs[0]
    # (a direction the tagger read as a verb too: "turn left", left/VERB xcomp, lemma leave)
    if any(c.lower in _DIRECTIONS for c in tree.children(v, "advmod", "prt", "compound:prt", "compound", "xcomp")):
        return None
    for c in tree.children(v, "conj"):  # "pick up and put away the cup"; not "turn around and face the counter"
        if c.upos == "VERB" and c.i > v.i and c.lemma in kb.verbs:
            shared = [o for o in tree.children(c, "obj")]
            if shared:
                return shared[0]
    # A noun the tagger coordinated with the verb is its object ("move and empty box and newspaper to the stand").
    nouns = [c for c in tree.children(v, "conj") if c.upos in ("NOUN", "PROPN") and c.i > v.i]
    if nouns:
        return nouns[0]
    # A coordinated verb shares its head's object ("open the drawer and close"), not when it has a subject of its
    # own: a clause of its own ("I open the fridge after that I take the red mug put it down", a transcript
    # without full stops), whose object is its own clause's noun, below.
    if v.dep == "conj" and v.head >= 0 and tree.tokens[v.head].upos == "VERB" and not tree.children(v, "nsubj"):
        inherited = tree.children(tree.tokens[v.head], "obj")
        if inherited and inherited[0].i < v.i:
            return inherited[0]
    for t in tree.tokens[v.i + 1:]:  # a misattached object: the first noun of the verb's own clause
        if t.sent != v.sent or t.upos in _CLAUSE_BOUNDARY and t.dep not in ("compound:prt",):
            if t.dep == "compound:prt" or (t.upos == "ADP" and t.dep in ("compound:prt", "prt")):
                continue
            break
        if t.upos in ("NOUN", "PROPN") or t.lower in _REFERRING:
            return _head_of_phrase(tree, t)
    return None


def _head_of_phrase(tree: Tree, t: Token) -> Token:
    """The head of the phrase that noun ``t`` modifies: "counter" for "kitchen" in "the kitchen counter", and "mug"
    for "red" in "the red mug", where the tagger read the colour as a proper noun (red/PROPN amod mug)."""
    while t.dep in ("compound", "amod") and t.head >= 0 and tree.tokens[t.head].upos in ("NOUN", "PROPN"):
        t = tree.tokens[t.head]
    return t


def _words(tree: Tree, kb: ParseConfig, head: Token) -> list[str]:
    """Compound modifiers of ``head`` (recursively), left to right, without attribute words."""
    out = []
    for c in sorted(tree.children(head, "compound"), key=lambda c: c.i):
        if c.i > head.i or c.upos not in ("NOUN", "PROPN") or c.lemma in kb.quantity_nouns:
            continue
        if _attribute(c.lower):
            continue
        out += _words(tree, kb, c) + [tree.names.get(c.i, c.lower)]
    return out


def _name(tree: Tree, kb: ParseConfig, noun: Token) -> tuple[Optional[str], Optional[str], Token]:
    """Name (compounds and head lemma), part noun, and the token that carries the name.

    A bare quantity noun ("take a slice") has no name of its own: None.
    """
    if noun.i in tree.names:
        return tree.names[noun.i], None, noun
    lemma = noun.lemma
    if lemma in kb.quantity_nouns or lemma in kb.part_nouns:
        part = lemma if lemma in kb.part_nouns else None
        inner = tree.of_object(noun)
        if inner is not None:
            name, inner_part, carrier = _name(tree, kb, inner)
            return name, part or inner_part, carrier
        words = _words(tree, kb, noun)
        if words:
            return " ".join(words), part, noun
        if part is None:
            return None, None, noun
    # An adjective the tagger made an object's head is named as said: "put the cleaner in" (cleaner/ADJ) is
    # the cleaner, not "clean".
    head = noun.lower if noun.lower in _PLURALIA or noun.upos == "ADJ" else lemma
    return " ".join(_words(tree, kb, noun) + [head]), None, noun


def _negated_after(tree: Tree, noun: Token, other: Token) -> bool:
    lo, hi = sorted((noun.i, other.i))
    return any(t.lower in ("not", "n't", "except", "instead") for t in tree.tokens[lo:hi + 1])


def _attribute_words(tree: Tree, noun: Token) -> list[Token]:
    """Words that may describe ``noun``: its modifiers, relative clauses, appositions."""
    words: list[Token] = []
    for c in tree.kids[noun.i]:
        base = c.dep.split(":")[0]
        if base in ("amod", "compound", "nummod", "advmod") or c.dep == "nmod:npmod":
            words.append(c)
            words += [x for x in tree.children(c, "conj")]
        elif c.dep == "acl:relcl" or base == "acl":
            words.append(c)
            for x in tree.kids[c.i]:
                if x.dep.split(":")[0] in ("acomp", "attr", "xcomp", "amod", "oprd", "conj", "advmod"):
                    words.append(x)
                    words += tree.children(x, "conj")
            words += [p for _, p in tree.preps(c)]
        elif base == "appos" and not _negated_after(tree, noun, c):
            words += _attribute_words(tree, c)
    for adp, p in tree.preps(noun):
        if adp in ("on", "to", "at", "in", "from", "near", "by", "toward", "towards"):
            words.append(p)
            words += tree.children(p, "amod", "compound")
    return words


def _attributes(tree: Tree, kb: ParseConfig, noun: Token, carrier: Token, verb: Optional[Token]) -> dict[str, Any]:
    words = _attribute_words(tree, noun) + (_attribute_words(tree, carrier) if carrier is not noun else [])
    if verb is not None and verb.lemma in _ACQUIRE:
        for adp, p in tree.preps(verb):
            if adp in ("on", "to", "at", "in", "from", "near", "by"):
                words += [p] + tree.children(p, "amod", "compound")
    colors: list[str] = []
    attrs: dict[str, Any] = {}
    for w in sorted(set(words), key=lambda t: t.i):
        lower = w.lower
        if lower in COLOR_LABELS and lower not in colors:
            colors.append(lower)
        elif lower in SIZES and w.upos in ("ADJ", "NOUN", "PROPN", "ADV"):
            attrs.setdefault("size", SIZES[lower])
        elif lower in POSITIONS and w.upos in ("ADJ", "NOUN", "PROPN", "ADV"):
            attrs.setdefault("position", POSITIONS[lower])
        elif lower in MATERIALS and w.upos in ("ADJ", "NOUN", "PROPN") and w.dep.split(":")[0] in ("amod", "compound"):
            attrs.setdefault("material", MATERIALS[lower])
    if colors:
        attrs = {"color": colors[0] if len(colors) == 1 else colors, **attrs}
    return attrs


def _refine(kb: ParseConfig, task: str, name: Optional[str]) -> str:
    """The object refines the task: opening a drawer is a slide, not a rotation."""
    table = kb.object_tasks.get(task, {})
    if name:
        for key in (name, name.split()[-1]):
            if key in table:
                return table[key]
    return task


def analyse(text: str, tokens: list[Token], names: dict[int, str], kb: ParseConfig, info: ParserInfo,
            caused_motion: bool = False) -> ParseResult:
    """The FoA filters of one parsed instruction; with ``caused_motion``, a verb that the knowledge database lacks is a
    pick-place where its clause says that its object goes somewhere (:func:`_caused_motion`)."""
    tree = Tree(tokens, names)
    history: list[tuple[Target, Token, str]] = []  # each object named, its token and its verb's task type
    tasks: list[TaskCandidate] = []
    said: list[str] = []  # the task verbs, each once as said (a gapped one's tasks are two)
    order: list[tuple[float, int]] = []  # when each task is done, as the text orders them (_when)
    for v in tokens:
        if tasks and (again := _the_same(tree, kb, v, history) or _elided(tree, kb, v, history)) is not None:
            # "then do the same with the banana", "and then the blue one to the right": the last manipulation
            # again, with that object
            last = max(zip(order, tasks), key=lambda p: p[0])[1]
            order.append(_when(tree, v))
            tasks.append(TaskCandidate(last.verb, again, _refine(kb, last.type, again.name)))
            continue
        if v.upos != "VERB" or (v.dep in _NOT_INSTRUCTED and not _purpose(tokens, v)):
            continue
        obj = _object(tree, kb, v)
        resolved = _resolve(tree, kb, obj, v, history) if obj is not None else None
        if resolved is not None and (resolved.name in kb.motion_nouns or resolved.name.split()[-1] in kb.motion_nouns):
            resolved = None  # "take two steps": a way of moving, not an object (nor what a pronoun refers to)
        if resolved is not None and not re.search(r"[^\W\d_]", resolved.name):
            resolved = None  # no letter in it: a symbol the tagger took for a noun ("pick %")
        if resolved is not None and obj is not None and obj.lower not in _REFERRING and obj.lemma != "one":
            history.append((resolved, obj, _refine(kb, kb.verbs.get(v.lemma, ""), resolved.name)))
        kind = kb.verbs.get(v.lemma) or ("pick-place" if caused_motion and resolved is not None and _caused_motion(tree, kb, v) else None)
        if kind is not None:
            when = _when(tree, v)
            said.append(v.lemma)
            order.append(when)
            tasks.append(TaskCandidate(v.lemma, resolved, _refine(kb, kind, resolved.name if resolved else None)))
            for other in _gapped(tree, v) if resolved is not None else []:  # "... and the knife on the board"
                also = _resolve(tree, kb, other, v, history)
                if also is not None:
                    history.append((also, other, _refine(kb, kind, also.name)))
                    order.append(when)
                    tasks.append(TaskCandidate(v.lemma, also, _refine(kb, kind, also.name)))
    if not tasks and not caused_motion:
        # No verb of the knowledge database: the instruction may still say that its object goes somewhere with
        # another ("organize the bars of soap on the tank"). Only then: beside a task verb, a verb with an object and
        # a place is mostly where to look or stand ("face the towel on the wall, grab the towel").
        return analyse(text, tokens, names, kb, info, caused_motion=True)
    tasks = [t for _, t in sorted(zip(order, tasks), key=lambda p: p[0])]  # stable: as said, but "before you ..."
    target = next((t.object for t in tasks if t.object is not None), None)  # the first step's, in time
    return ParseResult(text, said, target, tasks, info)


def _span(tree: Tree, t: Token) -> tuple[int, int]:
    """The first and last token index of ``t``'s subtree."""
    lo = hi = t.i
    for c in tree.kids[t.i]:
        a, b = _span(tree, c)
        lo, hi = min(lo, a), max(hi, b)
    return lo, hi


def _when(tree: Tree, v: Token) -> tuple[float, int]:
    """Where verb ``v``'s task falls in time, as a sort key: where it is said, unless its clause says it comes
    before or after another's ("before you close the oven, take the tray out": the closing after the taking, its
    clause's head and all of that head's clause; "take the juice out after opening the fridge": the opening first)."""
    t = v
    while t.head >= 0:
        head = tree.tokens[t.head]
        marker = None
        if t.dep == "advcl":
            # (not a marker with an object of its own: "after that I take the orange" is "then", said run on)
            marker = next((c.lower for c in tree.children(t, "mark") if not tree.kids[c.i]), None)
        elif t.dep == "pcomp" and head.upos == "ADP" and head.head >= 0:
            marker, head = head.lower, tree.tokens[head.head]
        if marker in ("before", "until"):
            return _span(tree, head)[1] + 0.5, v.i
        if marker in ("after", "once"):
            return _span(tree, head)[0] - 0.5, v.i
        t = head
    return float(v.i), v.i


def _the_same(tree: Tree, kb: ParseConfig, v: Token, history: list[tuple[Target, Token, str]]) -> Optional[Target]:
    """The object of "do the same with X" (``v`` is "do", which spaCy may tag an auxiliary), or None."""
    if v.lemma != "do" or v.upos not in ("VERB", "AUX") or not any(c.lemma == "same" for c in tree.children(v, "obj")):
        return None
    other = next((p for adp, p in tree.preps(v) if adp == "with" and p.upos in ("NOUN", "PROPN")), None)
    return _resolve(tree, kb, other, v, history) if other is not None else None


def _elided(tree: Tree, kb: ParseConfig, t: Token, history: list[tuple[Target, Token, str]]) -> Optional[Target]:
    """The object of a clause whose verb is left out, said after a manipulation: a noun that heads its own
    sentence with a place it goes to ("move the green bottle to the left, and then the blue bottle to the right"),
    or None. Without a place it goes to ("the red one.", "the plate on the left.": where it is) it names an object,
    and says no more."""
    if t.dep != "root" or t.upos not in ("NOUN", "PROPN"):
        return None
    if not any(adp in ("to", "into", "onto") and p.upos in ("NOUN", "PROPN") for adp, p in tree.preps(t)):
        return None
    return _resolve(tree, kb, t, t, history)


def _gapped(tree: Tree, v: Token) -> list[Token]:
    """Objects of ``v`` said again with the verb left out (gapping): "put the fork in the drawer and the knife on
    the board". spaCy coordinates the second object with the first place ("drawer ... and the knife") and attaches
    the second place to the verb; so a noun coordinated with one of the verb's places, followed by another of its
    places, is another object of the verb ("in the drawer and the cabinet", one place after, is not)."""
    places = [(adp, p) for adp, p in tree.preps(v) if adp in _GOALS]
    out = []
    for _, p in places:
        for c in tree.children(p, "conj"):
            if c.upos in ("NOUN", "PROPN") and any(q.i > c.i for _, q in places):
                out.append(c)
    return out


def _caused_motion(tree: Tree, kb: ParseConfig, v: Token) -> bool:
    """Whether ``v``, a verb not in the knowledge database, says that its object is moved: an instruction's own
    verb (not a purpose, "turn to face the sink") with an object of its own and a phrase of where it goes, whose
    noun is a place, not a direction ("face the counter to the right")."""
    if v.dep.split(":")[0] not in ("root", "conj") or not tree.children(v, "obj"):
        return False
    return any(adp in _GOALS and p.upos in ("NOUN", "PROPN") and p.lower not in _DIRECTIONS and p.lower not in POSITIONS
               and p.lemma not in kb.motion_nouns for adp, p in tree.preps(v))


def _purpose(tokens: list[Token], v: Token) -> bool:
    """A verb of purpose, "in order to V": what the demonstrator is to do, though parsed as a clause modifying
    "order" (spaCy: acl). ("so as to V" is parsed as the adverbial clause it is.)"""
    if v.head < 0:
        return False
    head = tokens[v.head]
    return head.lemma == "order" and head.head >= 0 and tokens[head.head].lower == "in"


def _antecedent(kb: ParseConfig, verb: Token, history: list[tuple[Target, Token, str]]) -> Target:
    """What a pronoun object of ``verb`` refers to: the last object named; for a verb of an articulated object
    (open, close), the last object such a verb had ("open the drawer, put the spoon in, close it")."""
    kind = kb.verbs.get(verb.lemma, "pick-place")
    if kind != "pick-place":
        for target, _, had in reversed(history):
            if had in ("rotate-linkage", "slide"):
                return target
    return history[-1][0]


def _resolve(tree: Tree, kb: ParseConfig, obj: Token, verb: Token, history: list[tuple[Target, Token, str]]) -> Optional[Target]:
    if obj.lower in _REFERRING or obj.lemma == "one" or obj.upos == "PRON":
        antecedent = _antecedent(kb, verb, history) if history else _preceding_noun(tree, kb, obj)
        if antecedent is None:
            return _numbered(tree, obj)
        own = _attributes(tree, kb, obj, obj, verb)
        return Target(antecedent.name, {**antecedent.attributes, **own}, antecedent.part)
    name, part, carrier = _name(tree, kb, obj)
    own = _attributes(tree, kb, obj, carrier, verb)
    if name is None:  # "a slice": of what was named before; with nothing before, the word itself ("the pink bar")
        # What is opened or closed is a container, not a quantity of something: "close the bag" closes the bag.
        if not history or kb.verbs.get(verb.lemma) in ("rotate-linkage", "slide"):
            return Target(obj.lemma, own)
        antecedent = history[-1][0]
        return Target(antecedent.name, {**antecedent.attributes, **own}, antecedent.part)
    return Target(name, own, part)


def _numbered(tree: Tree, obj: Token) -> Optional[Target]:
    """"one" that refers to nothing said before is a numeral naming one of several, its modifier the object
    ("place remote one and two on the seat", taggers reading the bare noun as an adjective): None when the
    modifier is an attribute ("the red one" with nothing before it names no object)."""
    if obj.lemma != "one":
        return None
    mods = [c for c in tree.children(obj, "amod", "compound", "nmod") if c.i < obj.i and c.upos in ("ADJ", "NOUN", "PROPN")]
    words = [c.lower for c in sorted(mods, key=lambda c: c.i)]
    if not words or any(_attribute(w) for w in words):
        return None
    return Target(" ".join(words), {})


def _preceding_noun(tree: Tree, kb: ParseConfig, obj: Token) -> Optional[Target]:
    for t in reversed(tree.tokens[: obj.i]):
        if t.upos in ("NOUN", "PROPN") and t.dep != "compound":
            name, part, carrier = _name(tree, kb, t)
            if name is not None:
                return Target(name, _attributes(tree, kb, t, carrier, None), part)
    return None


class LanguageParser:
    """The language parser: one backend loaded once, many instructions."""

    def __init__(self, backend: Backend, kb: ParseConfig) -> None:
        self.backend = backend
        self.kb = kb

    def parse_many(self, texts: list[str]) -> list[ParseResult]:
        """ParseResults of ``texts``, in order.

        Telegraphic speech drops the articles ("get ladle, wash it, return it
        to the table"), and a tagger then reads the bare noun after the verb
        as an adjective, so the verb has no object. Where a task verb's next
        word is a bare adjective or adverb and the instruction names no
        target, it is parsed again with "the" before that word.
        """
        prepared = [prepare(t, self.kb) for t in texts]
        parsed = self.backend.parse([p for p, _ in prepared])
        results = [analyse(text, toks, names, self.kb, self.backend.info)
                   for text, (_, names), toks in zip(texts, prepared, parsed)]
        again = {i: fixed for i, ((text, names), toks, r) in enumerate(zip(prepared, parsed, results))
                 if r.target is None and (fixed := _articled(text, names, toks, self.kb)) is not None}
        if again:
            redone = self.backend.parse([text for text, _, _ in again.values()])
            for (i, (_, names, at)), toks in zip(again.items(), redone):
                # Only a word that the article makes a noun was one ("get the ladle"); "get ready", "move closer"
                # and "pick up slowly" stay an adjective and adverbs, and name nothing.
                if not any(t.idx == at and t.upos in ("NOUN", "PROPN") for t in toks):
                    continue
                retry = analyse(texts[i], toks, names, self.kb, self.backend.info)
                if retry.target is not None:
                    results[i] = retry
        # No task verb at all: read as an imperative, its first word may be a verb that moves its object (analyse's
        # caused motion), though a tagger took it for a noun.
        bare = [i for i, r in enumerate(results) if not r.tasks]
        if bare:
            redo = [prepare(texts[i], self.kb, imperative=True) for i in bare]
            for i, (_, names), toks in zip(bare, redo, self.backend.parse([text for text, _ in redo])):
                retry = analyse(texts[i], toks, names, self.kb, self.backend.info)
                if retry.target is not None:
                    results[i] = retry
        return results

    def parse(self, text: str) -> ParseResult:
        return self.parse_many([text])[0]


def _articled(text: str, names: dict[int, str], tokens: list[Token], kb: ParseConfig) -> Optional[tuple[str, dict[int, str], int]]:
    """Prepared ``text`` (its names' offsets, and the word's) with "the" before the bare word that follows a task verb
    (and its particle) where the tagger read that word as an adjective or adverb ("get ladle": ladle/ADJ); None where
    there is none."""
    for k, t in enumerate(tokens):
        if t.upos != "VERB" or t.lemma not in kb.verbs:
            continue
        n = k + 1
        while n < len(tokens) and tokens[n].dep in ("compound:prt", "prt"):
            n += 1
        if n < len(tokens) and tokens[n].upos in ("ADJ", "ADV") and tokens[n].dep in ("acomp", "advmod", "amod", "oprd", "xcomp", "obj"):
            nxt = tokens[n]
            if nxt.lower in _DIRECTIONS or nxt.lower in COLOR_LABELS or nxt.lower in SIZES or nxt.lower in POSITIONS:
                continue
            shifted = {(o + 4 if o >= nxt.idx else o): name for o, name in names.items()}
            return text[: nxt.idx] + "the " + text[nxt.idx:], shifted, nxt.idx + 4
    return None
