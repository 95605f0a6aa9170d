#!/usr/bin/env python3
"""Writes the differential-test fixtures of crates/asp (srdqn-asp) with the real clingo.

Run through tools/asp_fixtures.sh, which makes the virtual environment with clingo==5.8.3.
Output, in crates/asp/tests/data/ (all deterministic for a given --seed):

  random_programs.txt  random stratified programs with clingo's answer
  malformed.txt        programs clingo rejects, with the line of clingo's first error
  doorkey_facts.txt    random per-step fact sets for rules/doorkey/{policy,action_map}.lp
  officeworld_facts.txt  the same for rules/officeworld/*.lp (task named in each case)

Format of a case (program text never has a line starting with '%%%'):

  %%% case NAME
  <program or facts>
  %%% answer            (or: %%% error LINE)
  SATISFIABLE           (then one shown atom per line) | UNSATISFIABLE | clingo's message
  %%% end
"""
import argparse
import os
import random
import re
import sys

import clingo

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
DATA = os.path.join(ROOT, "crates", "asp", "tests", "data")


def solve(program):
    """clingo's answer: ('SAT', sorted shown atoms) or ('UNSAT', None); raises on errors."""
    messages = []
    ctl = clingo.Control(["--warn=none"], logger=lambda code, msg: messages.append(msg))
    try:
        ctl.add("base", [], program)
        ctl.ground([("base", [])])
    except RuntimeError:
        raise ValueError(messages)
    models = []
    res = ctl.solve(on_model=lambda m: models.append(sorted(str(s) for s in m.symbols(shown=True))))
    if res.unsatisfiable:
        return ("UNSAT", None)
    assert len(models) == 1, program
    return ("SAT", models[0])


def record(out, name, program, answer):
    out.append(f"%%% case {name}\n{program.rstrip()}\n%%% answer\n")
    if answer[0] == "UNSAT":
        out.append("UNSATISFIABLE\n")
    else:
        out.append("SATISFIABLE\n" + "".join(a + "\n" for a in answer[1]))
    out.append("%%% end\n")


# ---------------------------------------------------------------- random stratified programs

CONSTS = ["a", "b", "c", "z", "key_red"]
STRINGS = ['"A"', '"s"', '"a b"', '""', '"x\\"y"']


POOL = []
MAX_FACTS = 12


def rand_ground(rng, depth=0):
    k = rng.random()
    if k < 0.35:
        return str(rng.randint(-4, 6))
    if k < 0.6:
        return rng.choice(CONSTS)
    if k < 0.72:
        return rng.choice(STRINGS)
    if depth < 1 and k < 0.9:
        f = rng.choice(["f", "g"])
        return f"{f}({','.join(rand_ground(rng, depth + 1) for _ in range(rng.randint(1, 2)))})"
    if depth < 1:
        return f"({rand_ground(rng, 1)},{rand_ground(rng, 1)})"
    return str(rng.randint(0, 3))


def gen_program(rng):
    global POOL
    # A small pool of ground terms per program, so that joins match.
    POOL = list(dict.fromkeys(rand_ground(rng) for _ in range(rng.randint(3, 7))))
    npred = rng.randint(3, 7)
    preds = []
    for i in range(npred):
        preds.append((f"p{i}", rng.randint(0, 3), rng.randint(0, 3)))  # name, arity, level
    # Same name with two arities sometimes.
    if rng.random() < 0.3:
        n, a, l = preds[0]
        preds.append((n, (a + 1) % 4, rng.randint(0, 3)))
    lines = []
    consts = {}
    if rng.random() < 0.3:
        consts["k"] = str(rng.randint(1, 3))
        lines.append(f"#const k = {consts['k']}.")
    if rng.random() < 0.3:
        lines.append("% a comment")
    for n, a, l in preds:
        if l > 1 and rng.random() < 0.6:
            continue
        for _ in range(rng.randint(1, MAX_FACTS)):
            args = [rng.choice(POOL) if rng.random() < 0.85 else rand_ground(rng) for _ in range(a)]
            if a and rng.random() < 0.15:
                args[0] = rng.choice(["1..3", "-1..1", "0..k" if consts else "2..3"])
            lines.append(f"{n}({','.join(args)})." if a else f"{n}.")
    nrules = rng.randint(2, 9)
    for _ in range(nrules):
        head = rng.choice(preds)
        r = gen_rule(rng, head, preds)
        if r:
            lines.append(r)
    for _ in range(rng.randint(0, 2) if rng.random() < 0.4 else 0):
        r = gen_rule(rng, None, preds)
        if r:
            lines.append(r)
    if rng.random() < 0.2:
        lines.insert(rng.randint(0, len(lines)), "%* block\ncomment *%")
    k = rng.random()
    if k < 0.4:
        for n, a, _ in rng.sample(preds, rng.randint(1, len(preds))):
            lines.append(f"#show {n}/{a}.")
    elif k < 0.45:
        lines.append("#show.")
    rng.shuffle(lines) if rng.random() < 0.3 else None
    return "\n".join(lines) + "\n"


VARS = ["X", "Y", "Z", "W"]


def gen_rule(rng, head, preds):
    level = head[2] if head else 4
    pos_cands = [p for p in preds if p[2] <= level and p[1] > 0]
    neg_cands = [p for p in preds if p[2] < level]
    if not pos_cands:
        return None
    body = []
    bound = []
    recursive = False
    for _ in range(rng.randint(1, 3)):
        n, a, l = rng.choice(pos_cands)
        if head and l == head[2]:
            recursive = True
        args = []
        for _ in range(a):
            k = rng.random()
            if k < 0.7:
                v = rng.choice(VARS[: rng.randint(2, 4)])
                args.append(v)
                bound.append(v)
            elif k < 0.75:
                args.append("_")
            elif k < 0.82:
                v = rng.choice(VARS)
                args.append(f"f({v})")
                bound.append(v)
            elif k < 0.87 and not (head and l == head[2]):
                # A linear term; not over a recursive atom (X+1 there would count forever).
                v = rng.choice(VARS)
                args.append(rng.choice([f"{v}+1", f"2*{v}", f"1-{v}", f"-{v}", f"3*({v}-1)"]))
                bound.append(v)
            else:
                args.append(rng.choice(POOL))
        body.append(f"{n}({','.join(args)})")
    if not bound:
        return None
    bound = sorted(set(bound))
    # Comparisons, assignments.
    for _ in range(rng.randint(0, 2)):
        k = rng.random()
        v = rng.choice(bound)
        op = rng.choice(["<", "<=", ">", ">=", "=", "!="])
        others = [b for b in bound if b != v]
        if k < 0.4 and others:
            body.append(f"{v} {op} {rng.choice(others)}")
        elif k < 0.75:
            body.append(f"{v} {op} {rng.choice(POOL) if rng.random() < 0.7 else rand_ground(rng)}")
        elif not recursive and "V" not in bound:
            body.append(f"V = {v} {rng.choice(['+', '-', '*'])} {rng.randint(-2, 3)}")
            bound.append("V")
        else:
            body.append(f"{v} + 1 {op} {rng.randint(-2, 4)}")
    for _ in range(rng.randint(0, 2)):
        if not neg_cands:
            break
        n, a, _ = rng.choice(neg_cands)
        args = [rng.choice(bound + ["_"]) if rng.random() < 0.8 else rng.choice(POOL) for _ in range(a)]
        body.append(f"not {n}({','.join(args)})" if a else f"not {n}")
    rng.shuffle(body)
    if head is None:
        return f":- {', '.join(body)}."
    n, a, _ = head
    hargs = []
    for _ in range(a):
        k = rng.random()
        if k < 0.7 or recursive:
            hargs.append(rng.choice(bound) if k < 0.9 or recursive else rng.choice(POOL))
        elif k < 0.85:
            hargs.append(f"{rng.choice(bound)}+{rng.randint(1, 2)}")
        else:
            hargs.append(f"h({rng.choice(bound)})")
    h = f"{n}({','.join(hargs)})" if a else n
    sep = rng.choice([", ", ","])
    return f"{h} :- {sep.join(body)}."


# ---------------------------------------------------------------- malformed programs

def mutate(rng, prog):
    k = rng.random()
    if k < 0.3:
        dots = [m.start() for m in re.finditer(r"\.(?!\.)", prog) if prog[m.start() - 1] != "."]
        if dots:
            i = rng.choice(dots)
            return prog[:i] + prog[i + 1:]
    if k < 0.55:
        i = rng.randint(0, len(prog))
        return prog[:i] + rng.choice([")", "(", ",", ":-", "$", "?", "!", "]", "not", "=", "..", "\"", "#foo", "X"]) + prog[i:]
    if k < 0.7:
        parens = [m.start() for m in re.finditer(r"[()]", prog)]
        if parens:
            i = rng.choice(parens)
            return prog[:i] + prog[i + 1:]
    if k < 0.85:
        # An unsafe rule.
        lines = prog.split("\n")
        lines.insert(rng.randint(0, len(lines)), rng.choice(["q(X) :- not r(X).", "q(X,Y) :- r(X).", "q(Y) :- r(X), Y < X.", "p(X).", ":- not r(Y)."]))
        return "\n".join(lines)
    lines = prog.split("\n")
    i = rng.randint(0, len(lines) - 1)
    lines[i] = lines[i][: rng.randint(0, len(lines[i]))]
    return "\n".join(lines)


FIXED_PROGRAMS = [
    # Lexical details.
    "a. %* x %* nested *% z *% b.",
    "a. %* x *%b.",
    "a.%",
    "a. % c\nb.",
    "p(1).p(2).",
    "p(a\n).",
    "p( - 3).",
    "p(1 - -3).",
    "p(--3).",
    "p(0x1F). p(0o17). p(0b101).",
    "p(a'). p(a''). p(_x). p(__y).",
    'p("\\\\"). p("a\\"b"). p("\\n").',
    # Rules and constraints.
    "p(1)  :-  .",
    "p :- q. q :- p.",
    ":- .",
    "p. :- p, not q.",
    "a :- not b. b :- c. c :- d.",
    "q(1). q(2). p :- q(X), q(Y), X < Y.",
    "x(1..3). y(X) :- x(X), not x(X+1).",
    "#show. a. #show a/0.",
    "#defined q/1. p :- q(1).",
    "a :- b; c. b. c.",
    # Constants.
    "#const n = -3. p(n). q(-n).",
    '#const s = "x". p(s).',
    "#const t = (1,2). p(t).",
    "#const f = g(h). p(f).",
    "#const a = b. #const b = 1. p(a).",
    "p(c) :- q(c). #const c=3. q(3).",
    # Arithmetic and its precedence.
    "p(X) :- X = 3 ** 2.",
    "p(X) :- X = |-3| * 2.",
    "p(X) :- X = 7 & 3.",
    "p(X) :- X = 5 ? 2.",
    "p(X) :- X = 5 ^ 1.",
    "p(X) :- X = ~5.",
    "p(X) :- X = -2 ** 2.",
    "p(X) :- X = 2 ** 3 ** 2.",
    "p(X) :- X = 10 - 3 - 2.",
    "p(X) :- X = 12 / 2 / 3.",
    "p(X) :- X = 1 + 2 * 3.",
    "p(X) :- X = 2 * 3 \\ 4.",
    "p(X) :- X = 3 & 1 + 1.",
    "p(X) :- X = 1 ? 2 ^ 3.",
    "p(X) :- X = 1 ^ 2 & 3.",
    "p(3). q(X/2, X\\2, -X/2, -X\\2, -7/2, -7\\2, 7/ -2) :- p(X).",
    "p(2147483647+1).",
    "p(7 \\ 0). q(1/0). r(2**(-1)). s(0**0). t((-2)**3).",
    "p(a). q(X+1) :- p(X).",
    # Terms, order, unification.
    "".join(f"t({t}). " for t in ["-3", "1", "a", "z", '"A"', '"s"', "f(1)", "(1,2)", "g", "f(1,1)", "g(0)", "f(a)", "f(z)", '""', "-a", "(1,)"])
    + "lt(X,Y) :- t(X), t(Y), X < Y. #show lt/2.",
    "t(-(1,2)). t(-f(1)). t(f(1,2)). t(-a). t((1,2)). lt(X,Y) :- t(X), t(Y), X < Y. #show lt/2.",
    'q(a). q("a"). q(1). p(X) :- q(X), X != a.',
    "q(f(a)). p(X) :- q(f(X)), X == a.",
    "p((a)). p(((1,2),)). p((1,2,)). p((,)). p(()).",
    "p(f(1,a)). q(X,Y) :- p(f(X,Y)). r(Y) :- p(X), f(Y,_) = X.",
    "p(1). q :- not r(_). s :- not p(_).",
    'p(f("s")). p(key_red). p((b,2)). p("s"). p(3). q(W) :- p(-W). #show q/1.',
    "p(1..6). q(X) :- p(2*(X+1)). r(X) :- p(1-X). s(X) :- p(3*X-1).",
    "p(-1,1). p(-3,1). p(0,1). p(2,-2). q(Y) :- p(Y,-Y).",
    "p(1..2, a..b). q(1..2, 3..4). r(3..1).",
]


FIXED_MALFORMED = [
    "#const n = 1.\np(n).\n#const n = 2.\n",
    "#const a = b.\n#const b = a.\np(a).\n",
    "p(1).\n%* never closed\nq.\n",
    "p(\"ab\ncd\").\n",
    "q(1).\np(X) :- X = Y, q(Y2).\n",
    "q(1).\np(X) :- q(X+X).\n",
    "q(1).\n\np(X) :-\n  not q(X).\n",
    "a :- b\nc :- d.\n",
    "p(1,.\n",
    "p(X) :- q(X), X < _.\nq(1).\n",
    "p :- q(X), not r(X, Y).\n",
    "p(1) :- q(\n",
    "a.\nb :- a, .\n",
    "a.\n\n\n:- a, not b(X).\n",
    "p(X) :- q(|X|).\nq(1).\n",
    "foo(1)..\n",
    "p(1). p($).\n",
    "p :- not.\n",
    "p((1,2).\n",
]


# ---------------------------------------------------------------- DoorKey and OfficeWorld facts

COLORS = ["red", "green", "blue", "purple", "yellow", "grey"]


def doorkey_facts(rng):
    """What the agent sees in one DoorKey step: typically 10 to 20 facts."""
    facts = []
    key = f"key_{rng.choice(COLORS)}"
    door = f"door_{rng.choice(COLORS) if rng.random() < 0.2 else key[4:]}"
    objects = []
    if rng.random() < 0.9:
        facts.append(f"key({key})")
        objects.append(key)
    if rng.random() < 0.9:
        facts.append(f"door({door})")
        objects.append(door)
    if rng.random() < 0.75:
        facts.append("goal(goal)")
        objects.append("goal")
    if rng.random() < 0.4:  # a distractor key and door of another colour
        c2 = rng.choice([c for c in COLORS if c != key[4:]])
        facts += [f"key(key_{c2})", f"door(door_{c2})"]
        objects += [f"key_{c2}", f"door_{c2}"]
    for x in objects:
        for y in objects:
            if x != y and x != "goal" and y != "goal" and x.split("_")[1] == y.split("_")[1]:
                facts.append(f"samecolor({x},{y})")
    if rng.random() < 0.5:
        facts.append(f"locked({door})")
    else:
        facts.append("unlocked")
    if rng.random() < 0.4:
        facts.append(f"carrying({key})")
    else:
        facts.append("notcarrying")
    for x in objects:
        for rel in rng.sample(["front", "on_left", "on_right", "straight"], rng.choice([1, 1, 2])):
            facts.append(f"{rel}({x})")
    if rng.random() < 0.3:
        facts.append("blocked")
    rng.shuffle(facts)
    return " ".join(f + "." for f in dict.fromkeys(facts))


def officeworld_facts(rng):
    facts = []
    for x in ["c1", "c2"][: rng.randint(0, 2)]:
        facts.append(f"coffee({x})")
    for x in ["m1"][: rng.randint(0, 1)]:
        facts.append(f"mail({x})")
    facts.append("office(o)")
    for x in ["a", "b", "c", "d"][: rng.randint(0, 4)]:
        facts.append(f"room({x})")
    if rng.random() < 0.5:
        facts.append("hasCoffee")
    if rng.random() < 0.3:
        facts.append("hasMail")
    for x in ["a", "b"]:
        if rng.random() < 0.4:
            facts.append(f"visited({x})")
    for x in ["c1", "c2", "m1", "o", "a", "b"]:
        for d in rng.sample(["up", "right", "down", "left"], rng.randint(0, 2)):
            facts.append(f"towards({x},{d})")
    for d in rng.sample(["up", "right", "down", "left"], rng.randint(0, 2)):
        facts.append(f"decoration({d})")
    rng.shuffle(facts)
    return " ".join(f + "." for f in facts)


def read(path):
    with open(os.path.join(ROOT, path)) as f:
        return f.read()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--programs", type=int, default=1000)
    ap.add_argument("--malformed", type=int, default=400)
    ap.add_argument("--fact-sets", type=int, default=300)
    ap.add_argument("--max-facts", type=int, default=12, help="most facts per predicate in random programs")
    args = ap.parse_args()
    global MAX_FACTS
    MAX_FACTS = args.max_facts
    rng = random.Random(args.seed)
    os.makedirs(DATA, exist_ok=True)

    out, n, sat, unsat, derived = [], 0, 0, 0, 0
    valid = []
    for i, prog in enumerate(FIXED_PROGRAMS):
        record(out, f"fixed-{i}", prog, solve(prog))
    while n < args.programs:
        prog = gen_program(rng)
        try:
            ans = solve(prog)
        except ValueError:
            continue
        if ans[1] is not None and len(ans[1]) > 400:
            continue
        record(out, f"random-{n}", prog, ans)
        if ans[1]:
            derived += sum(1 for a in ans[1] if not re.search(r"(^|\n)" + re.escape(a) + r"\.", prog))
        valid.append(prog)
        sat += ans[0] == "SAT"
        unsat += ans[0] == "UNSAT"
        n += 1
    with open(os.path.join(DATA, "random_programs.txt"), "w") as f:
        f.write("".join(out))
    print(f"random_programs.txt: {n} programs ({sat} satisfiable, {unsat} unsatisfiable), "
          f"{derived} shown atoms not among the facts")

    out, n = [], 0
    for prog in FIXED_MALFORMED:
        try:
            solve(prog)
            raise SystemExit(f"clingo accepts the fixed malformed program {prog!r}")
        except ValueError as e:
            msgs = [m for m in e.args[0] if ": error:" in m]
            line = re.match(r"<block>:(\d+):", msgs[0]).group(1)
            out.append(f"%%% case fixed-{n}\n{prog.rstrip()}\n%%% error {line}\n{msgs[0].strip()}\n%%% end\n")
            n += 1
    shipped = [read(f"rules/{f}") for f in ["doorkey/policy.lp", "doorkey/action_map.lp",
               "officeworld/deliver_coffee.lp", "officeworld/visit_ab.lp", "officeworld/action_map.lp"]]
    while n < args.malformed:
        # Typos in the shipped rule files (comments and all), and in random programs.
        prog = mutate(rng, rng.choice(shipped) if rng.random() < 0.25 else rng.choice(valid))
        try:
            solve(prog)
            continue
        except ValueError as e:
            msgs = [m for m in e.args[0] if ": error:" in m]
            if not msgs:
                continue
            m = re.match(r"<block>:(\d+):", msgs[0])
            if not m:
                continue
            out.append(f"%%% case malformed-{n}\n{prog.rstrip()}\n%%% error {m.group(1)}\n{msgs[0].strip()}\n%%% end\n")
            n += 1
    with open(os.path.join(DATA, "malformed.txt"), "w") as f:
        f.write("".join(out))
    print(f"malformed.txt: {n} programs")

    rules = read("rules/doorkey/policy.lp") + read("rules/doorkey/action_map.lp")
    out = []
    for i in range(args.fact_sets):
        facts = doorkey_facts(rng)
        record(out, f"doorkey-{i}", facts, solve(rules + facts))
    with open(os.path.join(DATA, "doorkey_facts.txt"), "w") as f:
        f.write("".join(out))
    print(f"doorkey_facts.txt: {args.fact_sets} fact sets")

    amap = read("rules/officeworld/action_map.lp")
    out = []
    for i in range(args.fact_sets):
        task = rng.choice(["deliver_coffee", "visit_ab"])
        facts = officeworld_facts(rng)
        record(out, f"{task}-{i}", facts, solve(read(f"rules/officeworld/{task}.lp") + amap + facts))
    with open(os.path.join(DATA, "officeworld_facts.txt"), "w") as f:
        f.write("".join(out))
    print(f"officeworld_facts.txt: {args.fact_sets} fact sets")


if __name__ == "__main__":
    sys.exit(main())
