"""MuJoCo simulation of the project's robots.

* :func:`sea_mjspec` — the robot's MuJoCo scene with a motor rotor and an elastic
  transmission (a fixed tendon) behind every actuated joint but the wheels;
* :class:`SeaSimulation` — the scene, the decentralised motor-side impedance controller and
  the centralised controller (θ_d = q_d + K_t⁻¹ τ_g, switchable) stepped at 1 kHz;
* :class:`ServoSimulation` — any robot's scene (a URDF robot's: :mod:`wbqp.sim.urdf_scene`)
  with rigid joints and position servos, gravity compensation as a feed-forward (optional);
* :func:`hold` — a controller and a simulation stepped together, with the standing figures.
"""

from .scene import SeaScene, sea_mjspec
from .simulation import HoldResult, SeaSimulation, ServoSimulation, hold

__all__ = ["HoldResult", "SeaScene", "SeaSimulation", "ServoSimulation", "hold", "sea_mjspec"]
