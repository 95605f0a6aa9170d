"""crates/py/README.md as written: its Python snippets run, and the calls it documents have
the signatures it gives them."""

import inspect
import pathlib
import re

import pytest

import srdqn

ROOT = pathlib.Path(__file__).resolve().parents[3]
README = (ROOT / "crates" / "py" / "README.md").read_text()


def snippets():
    """The README's ```python blocks, by the heading above each."""
    out = {}
    heading = None
    for part in re.finditer(r"^(#+ [^\n]*)$|^```python\n(.*?)^```", README, flags=re.M | re.S):
        if part.group(1):
            heading = part.group(1).lstrip("#").strip()
        else:
            out[heading] = part.group(2)
    return out


SNIPPETS = snippets()


def test_the_readme_has_the_snippets_run_here():
    assert set(SNIPPETS) == {
        "Environments",
        "Vector environments",
        "Reasoner",
        "Training",
        "SR-DQN on your environment",
    }


def test_own_environment_snippet_runs_and_its_rules_steer(capsys):
    scope = {}
    exec(SNIPPETS["SR-DQN on your environment"], scope)
    returns = scope["returns"]
    # Advised from the first step, most episodes reach the end; the run ends solving.
    assert sum(r > 0 for r in returns) > 0.5 * len(returns)
    solved = int(capsys.readouterr().out.rsplit("solved in the last 20: ", 1)[1].split()[0])
    assert solved >= 15


@pytest.mark.parametrize("heading", ["Environments", "Vector environments", "Reasoner"])
def test_snippet_runs(heading, monkeypatch):
    monkeypatch.chdir(ROOT)  # the snippets' paths are the repository's
    scope = {"srdqn": srdqn}  # imported by the page's first snippet
    if heading == "Vector environments":
        exec(SNIPPETS["Environments"], scope)  # `gym` comes from there
    exec(SNIPPETS[heading], scope)
    if heading == "Reasoner":
        assert scope["r"].solve(scope["facts"]) == ["do(pickup)"]
        assert scope["r"].solve_tuples(scope["facts"]) == [("do", "pickup")]


def test_training_snippet_runs(monkeypatch, tmp_path):
    # The README's run, shortened and into a temporary folder; every call after it as written.
    real = srdqn.train

    def short(config, out=None, **kwargs):
        sets = list(kwargs.pop("sets", None) or [])
        sets += ["budget.total_timesteps=2000", "eval.eval_freq=1000", "agent.learning_starts=500"]
        return real(config, out=tmp_path / "coffee", sets=sets, **kwargs)

    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(srdqn, "train", short)
    scope = {}
    exec(SNIPPETS["Training"], scope)
    policy = scope["policy"]
    returns = policy.evaluate(n_episodes=5)
    assert len(returns) == 5 and all(isinstance(r, float) for r in returns)
    assert len(policy.evaluate()) == policy.config["eval"]["n_eval_episodes"]


def plain(signature):
    """A signature as the README writes it: names and defaults, no annotations."""
    parts, keyword_only = [], False
    for p in signature.parameters.values():
        if p.name == "self":
            continue
        if p.kind is p.KEYWORD_ONLY and not keyword_only:
            parts.append("*")
            keyword_only = True
        if p.kind is p.VAR_KEYWORD:
            parts.append(f"**{p.name}")
        elif p.default is p.empty:
            parts.append(p.name)
        else:
            parts.append(f"{p.name}={p.default!r}")
    return ", ".join(parts)


def documented_calls():
    """Every `name(args)` in code quotes of the README that names a function or method of the
    package: `srdqn.train(...)`, `srdqn.load(...)`, and the Policy table's members."""
    calls = []
    for name, args in re.findall(r"`(?:srdqn\.)?(\w+)\(([^`()]*)\)`", README):
        target = getattr(srdqn, name, None) or getattr(srdqn.Policy, name, None)
        if callable(target):
            calls.append((name, args, target))
    return calls


def test_documented_signatures_are_the_real_ones():
    calls = documented_calls()
    names = {name for name, _, _ in calls}
    assert {"train", "load", "eval_seed", "act", "q_values", "eval_seeds", "evaluate"} <= names
    for name, args, target in calls:
        signature = inspect.signature(target)
        if "..." in args:
            # A call shown with placeholders (`srdqn.train(out=..., resume=True)`): its
            # keywords are the function's.
            for keyword in re.findall(r"(\w+)=", args):
                assert keyword in signature.parameters, f"{name}: {keyword}"
        else:
            assert plain(signature) == args, name


def test_reasoner_signature_has_its_defaults():
    # help() shows the text signature: real defaults, not `Ellipsis`.
    signature = inspect.signature(srdqn.Reasoner)
    assert str(signature) == "(program, inputs=(), filename='<program>')"
    assert "Ellipsis" not in str(signature) and "..." not in str(signature)
    # The defaults are the ones the constructor uses.
    r = srdqn.Reasoner("a. b :- a.")
    assert r.solve() == ["a", "b"]
    with pytest.raises(srdqn.AspError) as error:
        srdqn.Reasoner("a :- b")
    assert error.value.file == "<program>"
