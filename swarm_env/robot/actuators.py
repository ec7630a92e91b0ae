"""Wheel commands to body motion (differential drive).

A command of 1 drives a wheel forward at the e-puck's top speed (13 cm/s,
1000 e-puck units). The forward speed is the mean wheel speed and the turn
rate ``(v_left - v_right) / axle`` (positive turns right, as headings do in
swarm_env's frame, see ``epuck``).
"""

from __future__ import annotations

import numpy as np

from swarm_env.errors import ConfigError


def check_commands(actions: np.ndarray, n_robots: int) -> np.ndarray:
    """Return ``actions`` as float (N, 2), or raise naming the first bad entry."""
    commands = np.asarray(actions, dtype=float)
    if commands.shape != (n_robots, 2):
        raise ConfigError("actions.shape", commands.shape, f"({n_robots}, 2): left and right wheel per robot")
    bad = ~(np.abs(commands) <= 1.0)
    if np.count_nonzero(bad):
        robot, wheel = np.argwhere(bad)[0]
        raise ConfigError(f"actions[{robot}, {wheel}]", float(commands[robot, wheel]), "a wheel command in [-1, 1]")
    return commands


def body_motion(commands: np.ndarray, max_speed: float, axle: float) -> tuple[np.ndarray, np.ndarray]:
    """Forward speed (m/s) and turn rate (rad/s) for wheel commands (N, 2)."""
    wheel = commands * max_speed
    speed = 0.5 * (wheel[:, 0] + wheel[:, 1])
    turn_rate = (wheel[:, 0] - wheel[:, 1]) / axle
    return speed, turn_rate
