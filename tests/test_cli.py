"""wbqp model: the summary a user checks at a glance, and its errors."""

from __future__ import annotations

import subprocess
import sys

from wbqp.cli import main


def test_model_summary(capsys):
    assert main(["model", "centauro"]) == 0
    out = capsys.readouterr().out
    for text in ("nv = 45", "39 actuated joints", "113.66 kg", "home pelvis height = 0.71885 m", "support polygon"):
        assert text in out, text


def test_unknown_robot_exits_2(capsys):
    assert main(["model", "centaur"]) == 2
    assert "valid robots (closest first): centauro" in capsys.readouterr().err


def test_console_script_entry_point():
    out = subprocess.run([sys.executable, "-m", "wbqp.cli", "model", "centauro"], capture_output=True, text=True)
    assert out.returncode == 0 and "nv = 45" in out.stdout


def test_stack_command_checks_a_stack_file(capsys):
    from wbqp.cli import main

    assert main(["stack", "centauro_balance"]) == 0
    out = capsys.readouterr().out
    assert "contacts / (com + pelvis) / posture << joint_limits + velocity_limits" in out and "level costs" in out
    assert main(["stack", "no_such_stack"]) == 2
    assert "centauro_balance" in capsys.readouterr().err
