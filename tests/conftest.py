"""Shared fixtures: the project's CENTAURO model and the reference description in ../shared."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import wbqp

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO.parent / "shared" / "reference" / "centauro"


@pytest.fixture(scope="session")
def robot() -> wbqp.RobotModel:
    return wbqp.load_robot("centauro")


@pytest.fixture(scope="session")
def mj_model(robot):
    return robot.mujoco_model()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20170801)


@pytest.fixture(scope="session")
def reference_urdf() -> Path:
    path = REFERENCE / "centauro.urdf"
    if not path.is_file():
        pytest.skip(f"reference description not found at {path} (../shared is absent); CI has it")
    return path
