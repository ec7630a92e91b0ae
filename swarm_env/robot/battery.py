"""Battery and energy model (thesis 8.1.2, Table 8.1; see ``EnergyConfig``).

Power per robot is the sum of

* CPU and sensors, whenever the robot is powered;
* the radio, whenever it is on;
* each motor, in proportion to its wheel speed;
* a load term, in proportion to the contact force the robot pushes against,
  as a fraction of its motor force limit (a stalled motor draws no more than
  its limit, so the fraction stops at 1).

A robot whose battery is empty is flat: no power, no motion, no radio.
"""

from __future__ import annotations

import numpy as np

from swarm_env.config import EnergyConfig

JOULES_PER_WH = 3600.0


def power(
    config: EnergyConfig,
    powered: np.ndarray,
    radio_on: np.ndarray,
    commands: np.ndarray,
    load_fraction: np.ndarray,
) -> np.ndarray:
    """Electrical power of each robot, watts."""
    motors = config.motor_w_per_wheel * np.abs(commands).sum(axis=1)
    load = config.load_w * np.minimum(load_fraction, 1.0)
    watts = config.cpu_w + motors + load + config.radio_w * radio_on
    return np.where(powered, watts, 0.0)
