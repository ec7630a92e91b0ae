"""The forager's states and tuning constants (thesis 3.2.2), shared by its numpy step
(``agents/forager.py``) and its compiled kernels (``agents/forager_kernels.py``)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from swarm_env.agents.base import state_set

WANDER, APPROACH, ALIGN, PUSH, BACK_OFF = range(5)
STATE_NAMES = ("wander", "approach", "align", "push", "back_off")
LINED_UP = state_set(len(STATE_NAMES), ALIGN, PUSH)
"""States that keep their detour round the object."""
CLAIMING = state_set(len(STATE_NAMES), APPROACH, ALIGN, PUSH)
"""States that claim an object over the radio."""

SAME_OBJECT = 0.12
"""Two position estimates closer than this (m) are taken to be the same object."""
CLEARANCE = 0.015
"""Gap between robot and object at the pushing point, metres."""
LOST_AFTER = 3.0
"""Seconds without seeing the object before giving it up."""
ALIGN_TIMEOUT = 25.0
BACK_OFF_TIME = 1.5
OFF_LINE = np.radians(35.0)
TURNS = np.radians([0, 10, -10, 20, -20, 30, -30, 40, -40, 50, -50, 60, -60, 70, -70, 80, -80, 85, -85])
"""Candidate turns of the push line away from straight down, smallest first, towards the centre first."""
STALL_PROGRESS = 0.01
STALL_TIME = 3.0
DETOUR = np.radians(35.0)
"""Push direction error beyond which the robot aligns again."""


class ForagerMemory(NamedTuple):
    """What each forager carries from one step to the next, as the compiled kernels take it (the numpy
    step keeps the same arrays as attributes of the controller)."""

    state: np.ndarray
    target: np.ndarray
    clock: np.ndarray
    unseen: np.ndarray
    detour: np.ndarray
    best_depth: np.ndarray
    stalled: np.ndarray


class ForagerGeometry(NamedTuple):
    """The scenario's fixed distances that the forager's kernels need: the destination strip's top edge,
    the arena's side, the object's radius, how far from an object's centre a pusher touches it (``reach``),
    and the lowest pushing point's coordinate (``low``; the highest is ``arena_size - low``)."""

    strip_top: float
    arena_size: float
    object_radius: float
    reach: float
    low: float
