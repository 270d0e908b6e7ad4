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


def _serve_until_interrupted(args: list[str], prefix: str, timeout: float = 300.0) -> tuple[str, str, str]:
    """Start ``python -m wbqp.cli *args``, wait for the line starting with ``prefix`` (it ends with the page's
    address), fetch the page, then stop the command with Ctrl-C (SIGINT); returns (page, stdout, stderr)."""
    import os
    import re
    import signal
    import subprocess
    import sys
    import time
    import urllib.request

    proc = subprocess.Popen([sys.executable, "-m", "wbqp.cli", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env={**os.environ, "MUJOCO_GL": "egl"})
    try:
        end, lines = time.monotonic() + timeout, []
        while time.monotonic() < end:
            line = proc.stdout.readline()
            assert line or proc.poll() is None, f"exited early: {proc.stderr.read()[-3000:]}"
            lines.append(line)
            if line.startswith(prefix):
                break
        url = re.search(r"http://127\.0\.0\.1:\d+", lines[-1]).group(0)
        with urllib.request.urlopen(url, timeout=30) as response:
            page = response.read().decode()
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err[-3000:]
    return page, "".join(lines) + out, err


def test_view_command_serves_a_stack_live_until_ctrl_c():
    page, out, _ = _serve_until_interrupted(["view", "centauro_balance"], "live view of centauro_balance at")
    assert "<html" in page.lower()
    assert "live loop:" in out and "Hz (target 1000 Hz)" in out


def test_run_with_view_replays_the_results(tmp_path):
    page, out, _ = _serve_until_interrupted(["run", "centauro_com_circle", "--out", str(tmp_path), "--time-scale",
                                             "0.05", "--view"], "replay of")
    assert "<html" in page.lower() and (tmp_path / "trajectory.npz").is_file() and "metrics.json" in out


def test_view_command_errors(capsys, tmp_path):
    from wbqp.cli import main

    assert main(["view", "no_such_stack"]) == 2
    assert "no such stack file" in capsys.readouterr().err
    assert main(["view", str(tmp_path)]) == 2
    assert "no trajectory file" in capsys.readouterr().err
