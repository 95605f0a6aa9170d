"""The reasoner against clingo 5.8.3's Python package: the shipped rules on the recorded and
random fact sets (both query paths), clingo's own programs' errors, and the API's errors."""

import pathlib
import random
import re

import pytest

clingo = pytest.importorskip("clingo")

import srdqn  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[3]
RULES = ROOT / "rules"
DATA = ROOT / "crates" / "asp" / "tests" / "data"

DOORKEY_INPUTS = [
    (m.group(1), int(m.group(2)))
    for m in re.finditer(r'\("(\w+)", (\d+)\)', (DATA / "doorkey_inputs.rs.in").read_text())
]
OFFICE_INPUTS = [
    ("coffee", 1), ("mail", 1), ("office", 1), ("room", 1), ("hasCoffee", 0),
    ("hasMail", 0), ("visited", 1), ("towards", 2), ("decoration", 1),
]


def program(*files):
    return "\n".join((RULES / f).read_text() for f in files)


DOORKEY = program("doorkey/policy.lp", "doorkey/action_map.lp")
OFFICE = {
    "deliver_coffee": program("officeworld/deliver_coffee.lp", "officeworld/action_map.lp"),
    "visit_ab": program("officeworld/visit_ab.lp", "officeworld/action_map.lp"),
}


def clingo_answer(text):
    """Clingo's shown atoms (sorted strings), or None if unsatisfiable."""
    ctl = clingo.Control(["--warn=none"], logger=lambda code, msg: None)
    ctl.add("base", [], text)
    ctl.ground([("base", [])])
    models = []
    with ctl.solve(yield_=True) as handle:
        for model in handle:
            models.append(sorted(str(s) for s in model.symbols(shown=True)))
    assert len(models) <= 1, "stratified programs have at most one answer set"
    return models[0] if models else None


def cases(name):
    """(case name, facts text, expected answer or None) from a recorded fact-set file."""
    out = []
    for block in (DATA / name).read_text().split("%%% case ")[1:]:
        head, rest = block.split("\n", 1)
        facts, answer = rest.split("%%% answer\n", 1)
        lines = answer.split("%%% end")[0].split()
        expected = None if lines[0] == "UNSATISFIABLE" else sorted(lines[1:])
        out.append((head.strip(), facts, expected))
    return out


def as_tuples(facts_text):
    """Facts text as tuples ("samecolor", "key_blue", "door_blue") when simple."""
    out = []
    for atom in re.findall(r"([a-z]\w*)(?:\(([^()]*)\))?\.", facts_text):
        name, args = atom
        values = [int(a) if re.fullmatch(r"-?\d+", a) else a for a in args.split(",")] if args else []
        out.append((name, *values))
    return out


def test_doorkey_recorded_fact_sets_agree_with_clingo():
    r = srdqn.Reasoner(DOORKEY, inputs=DOORKEY_INPUTS, filename="doorkey.lp")
    recorded = cases("doorkey_facts.txt")
    assert len(recorded) >= 100
    for name, facts, expected in recorded:
        want = clingo_answer(DOORKEY + "\n" + facts)
        assert want == expected, f"{name}: the recorded answer is clingo's"
        assert r.solve(facts) == want, f"{name} (text)"
        assert r.solve(as_tuples(facts)) == want, f"{name} (tuples, fast path)"


def test_officeworld_recorded_fact_sets_agree_with_clingo():
    reasoners = {k: srdqn.Reasoner(v, inputs=OFFICE_INPUTS) for k, v in OFFICE.items()}
    recorded = cases("officeworld_facts.txt")
    assert len(recorded) >= 100
    for name, facts, expected in recorded:
        task = "deliver_coffee" if name.startswith("deliver_coffee") else "visit_ab"
        want = clingo_answer(OFFICE[task] + "\n" + facts)
        assert want == expected, name
        assert reasoners[task].solve(facts) == want, f"{name} (text)"
        assert reasoners[task].solve(as_tuples(facts)) == want, f"{name} (tuples)"


def random_doorkey_facts(rng):
    colors = ["red", "green", "blue", "purple", "yellow", "grey"]
    objects = [f"key_{c}" for c in rng.sample(colors, rng.randint(0, 3))]
    objects += [f"door_{c}" for c in rng.sample(colors, rng.randint(0, 2))] + ["goal"]
    facts = []
    for o in objects:
        kind = o.split("_")[0]
        if rng.random() < 0.9:
            facts.append((kind, o))
        for where in ("front", "on_left", "on_right", "straight"):
            if rng.random() < 0.3:
                facts.append((where, o))
        if kind == "door" and rng.random() < 0.5:
            facts.append(("locked", o))
    for a in objects:
        for b in objects:
            if a != b and a.split("_")[-1] == b.split("_")[-1] and rng.random() < 0.8:
                facts.append(("samecolor", a, b))
    keys = [o for o in objects if o.startswith("key")]
    if keys and rng.random() < 0.5:
        facts.append(("carrying", rng.choice(keys)))
    elif rng.random() < 0.8:
        facts.append(("notcarrying",))
    for flag in ("unlocked", "blocked"):
        if rng.random() < 0.3:
            facts.append((flag,))
    return facts


def text_of(facts):
    return "".join(f"{f[0]}({','.join(map(str, f[1:]))}).\n" if len(f) > 1 else f"{f[0]}.\n" for f in facts)


def test_doorkey_random_fact_sets_agree_with_clingo():
    rng = random.Random(14)
    r = srdqn.Reasoner(DOORKEY, inputs=DOORKEY_INPUTS)
    plain = srdqn.Reasoner(DOORKEY)  # no inputs declared: every query takes the text path
    nonempty = 0
    for i in range(300):
        facts = random_doorkey_facts(rng)
        want = clingo_answer(DOORKEY + "\n" + text_of(facts))
        assert r.solve(facts) == want, f"set {i}: {facts}"
        assert plain.solve(facts) == want, f"set {i} (text path): {facts}"
        nonempty += bool(want)
    assert nonempty > 50


def test_officeworld_random_fact_sets_agree_with_clingo():
    rng = random.Random(15)
    places = ["c1", "c2", "m1", "o", "a", "b", "c", "d"]
    dirs = ["up", "down", "left", "right"]
    for task, text in OFFICE.items():
        r = srdqn.Reasoner(text, inputs=OFFICE_INPUTS)
        for i in range(150):
            facts = []
            for p, kind in zip(places, ["coffee", "coffee", "mail", "office", "room", "room", "room", "room"]):
                if rng.random() < 0.8:
                    facts.append((kind, p))
                for d in dirs:
                    if rng.random() < 0.2:
                        facts.append(("towards", p, d))
            facts += [("decoration", d) for d in dirs if rng.random() < 0.2]
            facts += [("visited", p) for p in "abcd" if rng.random() < 0.3]
            facts += [(f,) for f in ("hasCoffee", "hasMail") if rng.random() < 0.4]
            want = clingo_answer(text + "\n" + text_of(facts))
            assert r.solve(facts) == want, f"{task} set {i}: {facts}"


def test_answers_as_tuples():
    r = srdqn.Reasoner('p(1). p(a). p("s"). p(f(x, -2)). q(X) :- p(X).\n#show q/1.')
    assert r.solve() == ['q("s")', "q(1)", "q(a)", "q(f(x,-2))"]
    assert r.solve_tuples() == [("q", '"s"'), ("q", 1), ("q", "a"), ("q", "f(x,-2)")]
    assert srdqn.Reasoner("a. :- a.").solve() is None
    assert srdqn.Reasoner("b :- c.", inputs=[("c", 0)]).solve([("c",)]) == ["b", "c"]


def clingo_first_error_line(text):
    messages = []
    ctl = clingo.Control(["--warn=none"], logger=lambda code, msg: messages.append(msg))
    try:
        ctl.add("base", [], text)
        ctl.ground([("base", [])])
    except RuntimeError:
        pass
    for m in messages:
        found = re.match(r"<block>:(\d+):(\d+)", m)
        if found and "error" in m:
            return int(found.group(1))
    return None


def test_rejected_programs_raise_asp_error_at_clingos_line():
    """The 400 malformed programs of the Rust differential tests: clingo rejects each; we
    raise AspError with file, line (within one line of clingo's first error, as the Rust
    test) and column."""
    blocks = (DATA / "malformed.txt").read_text().split("%%% case ")[1:]
    assert len(blocks) >= 100
    for block in blocks:
        name, rest = block.split("\n", 1)
        text = rest.split("%%% error")[0]
        line = clingo_first_error_line(text)
        assert line is not None, f"{name}: clingo accepts it"
        with pytest.raises(srdqn.AspError) as caught:
            srdqn.Reasoner(text, filename="case.lp")
        e = caught.value
        assert e.file == "case.lp" and e.col >= 1 and e.message, name
        assert abs(e.line - line) <= 1, f"{name}: ours {e.line}, clingo's {line}: {e}"
        assert e.diagnostics[0] == (e.file, e.line, e.col, e.message)
        assert str(e).startswith(f"case.lp:{e.line}:{e.col}: error: ")


def test_errors_in_facts_name_the_facts_source():
    r = srdqn.Reasoner("a :- b.")
    with pytest.raises(srdqn.AspError) as caught:
        r.solve("b.\nc(X).")
    assert (caught.value.file, caught.value.line) == ("<facts>", 2)


def test_bad_facts_raise_type_or_value_errors():
    r = srdqn.Reasoner("a(X) :- b(X).", inputs=[("b", 1)])
    for bad, error in [
        ([1], TypeError),
        ([()], ValueError),
        ([(1, "a")], TypeError),
        ([("B", "a")], ValueError),
        ([("b", True)], TypeError),
        ([("b", 2**40)], ValueError),
        ([("b", 1.5)], TypeError),
        (5, TypeError),
    ]:
        with pytest.raises(error):
            r.solve(bad)
    with pytest.raises(ValueError, match="not a predicate name"):
        srdqn.Reasoner("a.", inputs=[("Bad", 0)])
    # A fact of a declared input with the wrong arity takes the text path: clingo's answer.
    assert r.solve([("b", "x", "y"), ("b", "z")]) == ["a(z)", "b(x,y)", "b(z)"]
