"""wbqp: whole-body control of leg-wheeled robots by strict-priority quadratic programming.

Public names: :func:`load_robot`, :class:`RobotModel`, and the errors in :mod:`wbqp.errors`.
"""

from __future__ import annotations

import logging

from .errors import (
    DescriptionError,
    FrameNotFound,
    InvalidInput,
    JointNotFound,
    RobotNotFound,
    WbqpError,
)
from .robot import RobotModel, load_robot

__version__ = "0.1.0"

logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "DescriptionError",
    "FrameNotFound",
    "InvalidInput",
    "JointNotFound",
    "RobotModel",
    "RobotNotFound",
    "WbqpError",
    "load_robot",
]
