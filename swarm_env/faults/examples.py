"""Three fault models built on the plug-in interface (``swarm_env/faults/models.py``), none in the thesis.

They are ready to use, and show what a model of one's own looks like: one works from the
time since onset, one draws from the env's generator, and one keeps state for an episode.
Name them in a fault spec by path, for example
``{"device": "compass", "mode": "swarm_env.faults.examples:CompassDrift", "count": 1}`` or
``swarm-env run wander --faults 1 --fault-type compass:swarm_env.faults.examples:CompassDrift``.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from swarm_env.faults.models import Strike


class CompassDrift:
    """A compass whose error grows steadily from onset, ``magnitude`` rad/s (default 0.05)."""

    device: ClassVar[str] = "compass"
    default_magnitude: ClassVar[float] = 0.05

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        """Turn each struck robot's reading by ``magnitude * since_onset``."""
        values[strike.robots] += strike.magnitude * strike.since_onset


class WheelJitter:
    """Motors that carry out each wheel command with Gaussian error of standard deviation ``magnitude``
    (a fraction of full speed, default 0.3), saturating at full speed as a motor does."""

    device: ClassVar[str] = "motors"
    default_magnitude: ClassVar[float] = 0.3

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        """Add the error to both wheels of each struck robot, then saturate at [-1, 1]."""
        robots = strike.robots
        jittered = values[robots] + strike.magnitude[:, None] * strike.rng.standard_normal((len(robots), 2))
        values[robots] = np.clip(jittered, -1.0, 1.0)


class GpsDropout:
    """A GPS receiver that loses its fix on a fraction ``magnitude`` of steps (default 0.5) and then
    reports the last fix it had, as receivers do while they reacquire satellites."""

    device: ClassVar[str] = "gps"
    default_magnitude: ClassVar[float] = 0.5
    max_magnitude: ClassVar[float] = 1.0

    def __init__(self) -> None:
        self.held: np.ndarray | None = None
        """Each robot's last fix (NaN before its first), kept for the episode: the injector makes a new
        model for each."""

    def apply(self, values: np.ndarray, strike: Strike) -> None:
        """On a lost step, report the held fix; otherwise hold the new one."""
        if self.held is None:
            self.held = np.full(values.shape, np.nan)
        robots = strike.robots
        lost = (strike.rng.random(len(robots)) < strike.magnitude) & ~np.isnan(self.held[robots, 0])
        values[robots[lost]] = self.held[robots[lost]]
        self.held[robots] = values[robots]
