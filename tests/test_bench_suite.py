"""benchmarks/suite.py: the benchmark suite in quick mode (120 ticks, no scaling: about 20 s), and ``wbqp bench``.

The strict-priority claim checked on the run: in the conflict variant the ``default``
backend gives up at most 1e-6 m of level 2 (pelvis z, CoM x, y) against its own
reference run (measured: 1e-16 m on the pelvis height, 4.4e-7 m on the CoM after 350
ticks: the second-order error of the hands' fast steps).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

import wbqp
from benchmarks import suite
from benchmarks.peers import available_peers
from wbqp.cli import main

TICKS, WARMUP = 100, 20


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    cfg = suite.SuiteConfig.quick(out, ticks=TICKS, warmup=WARMUP, results_dir=out / "results", progress=False)
    return out, suite.run_suite(cfg)


def _libraries() -> list[str]:
    return wbqp.hqp.backends() + [name for name, reason in available_peers().items() if reason is None]


def test_files_are_written(quick_run):
    out, res = quick_run
    for name in ("report.md", "results.csv", "tick_times.png", "conflict_level2.png"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    dated = list((out / "results").glob("bench_*.md"))
    assert len(dated) == 1 and dated[0].read_text() == (out / "report.md").read_text()
    assert not (out / "scaling.png").exists() and not res.scaling  # quick mode: no scaling


def test_every_library_and_variant_has_finite_numbers(quick_run):
    out, res = quick_run
    rows = {(r.library, r.variant): r for r in res.robot}
    assert set(rows) == {(lib, v) for lib in _libraries() for v in ("reference", "conflict")}
    for r in res.robot:
        assert r.ticks == TICKS, (r.library, r.variant, r.note)
        for value in (r.median_us, r.p99_us, r.ratio_placo, r.ratio_mink, r.contact_drift, r.pelvis_z, r.pelvis_rot,
                      r.com_xy, r.arm_pos, r.arm_rot, r.posture_rms, r.position_violation, r.velocity_violation):
            assert math.isfinite(value), (r.library, r.variant, r)
    report = (out / "report.md").read_text()
    for lib in _libraries():
        assert report.count(f"| {lib} |") >= 5, lib  # 2 cost tables, 2 error tables, the quality table
    with (out / "results.csv").open() as f:
        medians = {(row["library"], row["variant"]) for row in csv.DictReader(f)
                   if row["section"] == "robot" and row["metric"] == "median_us" and math.isfinite(float(row["value"]))}
    assert medians == set(rows)


def test_default_backend_gives_up_no_level_2_error(quick_run):
    out, res = quick_run
    q = {r.library: r for r in res.quality}["default"]
    assert math.isfinite(q.z_max) and math.isfinite(q.com_max) and math.isfinite(q.rot_max)
    assert q.z_max <= 1e-6 and q.com_max <= 1e-6
    assert "default" in (out / "report.md").read_text().split("### Conflict variant")[1].split("###")[0]


def test_bench_from_an_install_says_to_use_a_checkout(tmp_path, monkeypatch, capsys):
    import wbqp.cli

    monkeypatch.setattr(wbqp.cli, "__file__", str(tmp_path / "site-packages" / "wbqp" / "cli.py"))
    assert main(["bench", "--out", str(tmp_path / "out")]) == 2
    assert "source checkout" in capsys.readouterr().err


def test_bench_options_are_the_suite_s(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--help"])
    assert exc.value.code == 0 and "--quick" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["model", "centauro", "--quick"])  # other commands still refuse unknown options
    assert Path(suite.__file__).parent.name == "benchmarks"
