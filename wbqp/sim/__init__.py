"""MuJoCo simulation of the project's robots with series-elastic joints (report §2.3, eq. 13–14).

* :func:`sea_mjspec` — the robot's MuJoCo scene with a motor rotor and an elastic
  transmission (a fixed tendon) behind every actuated joint but the wheels;
* :class:`SeaSimulation` — the scene, the decentralised motor-side impedance controller and
  the centralised controller (θ_d = q_d + K_t⁻¹ τ_g, switchable) stepped at 1 kHz.
"""

from .scene import SeaScene, sea_mjspec
from .simulation import SeaSimulation

__all__ = ["SeaScene", "SeaSimulation", "sea_mjspec"]
