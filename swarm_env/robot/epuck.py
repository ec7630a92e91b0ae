"""E-puck geometry, limits and sensor tables (thesis 3.2.1, Tables 3.1-3.2).

Robot frame used everywhere in swarm_env: ``forward`` along the heading and
``right`` 90 degrees clockwise of it seen from above. World coordinates are
the thesis's Webots floor coordinates (x = X, y = Z), so a robot with
heading ``theta`` faces ``(cos theta, sin theta)`` and its right side is
``(-sin theta, cos theta)``; "north" (Webots -Z) is ``theta = -pi/2``.
"""

from __future__ import annotations

import math

import numpy as np

BODY_RADIUS = 0.0375
"""75 mm body diameter (Table 3.1)."""
WHEEL_RADIUS = 0.0205
"""41 mm wheel diameter (Table 3.1)."""
AXLE = 0.052
"""52 mm between the wheels (Table 3.1)."""
MAX_SPEED = 0.13
"""13 cm/s top linear speed (Table 3.1); 1000 e-puck speed units."""
SPEED_UNITS = 1000.0
"""Webots e-puck speed units at full speed, as used by eq. A.1-A.2."""
MASS = 0.15
"""About 150 g (Cyberbotics e-puck model)."""
MOTOR_FORCE = 0.25
"""Traction limit of both wheels together, newtons. Our assumption: the thesis
gives no figure; 0.25 N lets one robot slide a 50 g cylinder (0.15 N of floor
friction) but not a load of over about 85 g at mu = 0.3."""

# Table 3.2: sensor positions (X, Z in mm, robot frame: X = axle, -Z = forward)
# and orientations (degrees, counter-clockwise from +X in the zOx plane).
_TABLE_3_2 = (
    ("ps0", 10.0, -30.0, 72.8),
    ("ps1", 25.0, -22.0, 44.1),
    ("ps2", 31.0, 0.0, 0.0),
    ("ps3", 15.0, 30.0, 298.5),
    ("ps4", -15.0, 30.0, 241.2),
    ("ps5", -31.0, 0.0, 179.9),
    ("ps6", -25.0, -22.0, 135.8),
    ("ps7", -10.0, -30.0, 107.2),
)
IR_NAMES: tuple[str, ...] = tuple(row[0] for row in _TABLE_3_2)
IR_FORWARD = np.array([-row[2] / 1000.0 for row in _TABLE_3_2])
"""Sensor origin along the robot's forward axis, metres."""
IR_RIGHT = np.array([row[1] / 1000.0 for row in _TABLE_3_2])
"""Sensor origin along the robot's right axis, metres."""
IR_BEARING = np.array([math.remainder(math.radians(90.0 - row[3]), 2 * math.pi) for row in _TABLE_3_2])
"""Sensor direction relative to the heading, radians, positive to the right."""
IR_RIGHT_SIDE = np.array([0, 1, 2, 3])
"""ps0-ps3 look to the robot's right, ps4-ps7 to its left."""
IR_LEFT_SIDE = np.array([4, 5, 6, 7])
IR_FRONT = np.array([0, 1, 6, 7])
"""ps0, ps1, ps6, ps7: the sensors that touch what a robot pushes."""
IR_TOUCH = 0.1
"""Normalised IR reading above which a sensor counts as touching (about 2 cm, from the table below)."""

# Webots e-puck distance-sensor lookup table: distance (m) -> raw value.
IR_TABLE_DISTANCE = np.array([0.0, 0.005, 0.01, 0.015, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07])
IR_TABLE_VALUE = np.array([4095.0, 2133.33, 1465.73, 601.46, 383.84, 234.93, 158.03, 120.0, 104.09, 67.19])
IR_MAX_VALUE = 4095.0
IR_RANGE = float(IR_TABLE_DISTANCE[-1])
IR_RELATIVE_NOISE = 0.05
"""Relative Gaussian noise on the raw value. Our default: the noise column of
the Webots table is not given in the thesis (Fig. A.5 is lost)."""
IR_GAIN_SPREAD = 0.05
"""Per-sensor gain spread (sigma of a multiplicative factor drawn per episode),
so that "each sensor is slightly different" (3.2.2, A.4)."""

# Ground sensors gs0-gs2 (e-puck ground module): under the front, 1 cm apart.
GROUND_FORWARD = np.array([0.03, 0.03, 0.03])
GROUND_RIGHT = np.array([-0.01, 0.0, 0.01])
FLOOR_REFLECTANCE = 0.9
COLLAR_REFLECTANCE = 0.05

N_IR = len(IR_NAMES)
N_GROUND = len(GROUND_FORWARD)
N_LEDS = 10
"""Eight red ring LEDs, the body LED and the power LED (Table 3.1)."""
