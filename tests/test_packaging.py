"""Packaging: every package directory is installed, and the shipped data is found by name."""

from __future__ import annotations

from pathlib import Path

import pytest

from wbqp import _paths

REPO = Path(__file__).resolve().parents[1]


def test_every_package_directory_is_listed_in_pyproject():
    tomllib = pytest.importorskip("tomllib", reason="tomllib is in the standard library from Python 3.11")
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    found = {".".join(p.parent.relative_to(REPO).parts) for p in (REPO / "wbqp").rglob("__init__.py")}
    assert found <= listed, f"add to [tool.setuptools] packages: {sorted(found - listed)}"
    assert config["package-dir"]["wbqp._stacks"] == "tasks" and config["package-dir"]["wbqp._robots"] == "robots"


def test_shipped_stack_files_are_found_by_name():
    names = _paths.available_stacks()
    assert {"centauro_balance", "centauro_pelvis"} <= set(names)
    assert _paths.find_stack("centauro_balance").name == "centauro_balance.yaml"
