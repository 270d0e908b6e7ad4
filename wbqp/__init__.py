"""wbqp: whole-body control by strict-priority quadratic programming: CENTAURO first, any URDF robot.

Public names: :func:`load_robot`, :class:`RobotModel`, :class:`Stack`, :func:`load_stack`,
:class:`IKController`, and the errors in :mod:`wbqp.errors`. Task types are in
:mod:`wbqp.tasks`, constraint types in :mod:`wbqp.constraints`, the solvers in :mod:`wbqp.hqp`.
"""

from __future__ import annotations

import logging

from . import constraints, control, tasks
from .contacts import ContactGeometry
from .controller import IKController
from .errors import (
    DescriptionError,
    FrameNotFound,
    InvalidInput,
    JointNotFound,
    MissingDependency,
    RobotNotFound,
    StackFileError,
    StateNotFound,
    WbqpError,
)
from .robot import RobotModel, load_robot
from .stack import Stack
from .stackfile import load_stack

__version__ = "0.1.0"

logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "ContactGeometry",
    "DescriptionError",
    "FrameNotFound",
    "IKController",
    "InvalidInput",
    "JointNotFound",
    "MissingDependency",
    "RobotModel",
    "RobotNotFound",
    "Stack",
    "StackFileError",
    "StateNotFound",
    "WbqpError",
    "constraints",
    "control",
    "load_robot",
    "load_stack",
    "tasks",
]
