"""The examples run (the parts that need no extra packages)."""

import runpy
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_sb3_doorkey_env_only(monkeypatch, capsys):
    # The SB3 part needs stable-baselines3 (PyTorch); --env-only times the environments alone.
    monkeypatch.setattr(sys, "argv", ["sb3_doorkey.py", "--env-only", "--steps", "500"])
    runpy.run_path(str(EXAMPLES / "sb3_doorkey.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert "srdqn" in out and "minigrid" in out and "speed-up" in out
