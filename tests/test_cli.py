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


def test_run_command_writes_metrics_and_plots(tmp_path, capsys):
    import json

    from wbqp.cli import main

    assert main(["run", "centauro_com_circle", "--out", str(tmp_path), "--time-scale", "0.1"]) == 0
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["kind"] == "com_circle" and metrics["with_centralised"]["upright"]
    assert (tmp_path / "com_circle.png").is_file() and "metrics.json" in capsys.readouterr().out
    assert main(["run", "centauro_com_circle", "--out", str(tmp_path), "--time-scale", "0"]) == 2
