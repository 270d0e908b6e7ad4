"""Packaging: every package directory is installed, and the shipped data is found by name."""

from __future__ import annotations

from pathlib import Path

import pytest

from wbqp import _paths

REPO = Path(__file__).resolve().parents[1]


def test_the_wheel_ships_the_package_and_its_data():
    """scikit-build-core installs wbqp/ (all of its subpackages) and CMake the data folders."""
    tomllib = pytest.importorskip("tomllib", reason="tomllib is in the standard library from Python 3.11")
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["scikit-build"]
    assert config["wheel"]["packages"] == ["wbqp"]
    cmake = (REPO / "CMakeLists.txt").read_text()
    assert "install(DIRECTORY robots/ DESTINATION wbqp/_robots" in cmake
    assert "install(DIRECTORY tasks/ DESTINATION wbqp/_stacks" in cmake


def test_the_native_core_is_built():
    from wbqp import _core

    info = _core.build_info
    assert info["build_type"] == "Release" and not info["assertions"]
    assert info["pinocchio_headers"] == "3.8.0"  # the headers of the pin wheel it runs beside


def test_shipped_stack_files_are_found_by_name():
    names = _paths.available_stacks()
    assert {"centauro_balance", "centauro_pelvis"} <= set(names)
    assert _paths.find_stack("centauro_balance").name == "centauro_balance.yaml"
