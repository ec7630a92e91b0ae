"""The pair transporter's states and tuning constants (thesis 6.1-6.2), shared by its numpy step
(``agents/transporter.py``) and its compiled kernels (``agents/transporter_kernels.py``)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from swarm_env.agents.base import state_set

WANDER, APPROACH, ALIGN, WAIT, JOIN, PUSH, REGROUP, BACK_OFF = range(8)
STATE_NAMES = ("wander", "approach", "align", "wait", "join", "push", "regroup", "back_off")
SIGHTING = state_set(len(STATE_NAMES), APPROACH, ALIGN, WAIT, PUSH, REGROUP)
"""States that track the container with the camera."""
PARTNERED = state_set(len(STATE_NAMES), JOIN, PUSH, REGROUP)
"""States that can follow a partner's view of the container."""
FINDING = state_set(len(STATE_NAMES), APPROACH, ALIGN, WAIT)
"""A finder's states before the pair moves."""
PAIRING = state_set(len(STATE_NAMES), WAIT, JOIN, PUSH, REGROUP)
"""States in which a robot has, or waits for, a partner."""
STARTING = state_set(len(STATE_NAMES), WAIT, JOIN, REGROUP)
"""States that start (or restart) pushing once both robots are ready."""
CARRYING = state_set(len(STATE_NAMES), PUSH, REGROUP)
"""States that move the container."""
PLACING = state_set(len(STATE_NAMES), ALIGN, WAIT, JOIN, REGROUP)
"""States that hold a slot beside the container."""
TO_LOADING, TO_COLLECTION = 0, 1

SAME_OBJECT = 0.15
LOST_AFTER = 4.0
PUSH_BLIND = 2.0
CARRY_UNSEEN = 15.0
"""Seconds a pushing pair may go on with neither camera seeing the container, even while touching something:
pushers that lose the container and push each other (or a wall) would otherwise carry a phantom. Normal
pushing leaves both cameras blind for at most about 5 s."""
PEER_SILENT = 3.0
WAIT_TIMEOUT = 240.0
JOIN_TIMEOUT = 90.0
APPROACH_TIMEOUT = 60.0
"""Seconds a finder may drive towards a container it has seen before it gives up and leaves that container
alone for a while: a finder blocked on its way (against another container, which one robot cannot move)
would otherwise approach for ever."""
ALIGN_TIMEOUT = 90.0
"""Seconds a finder may circle for its slot; a slot it cannot reach (against a wall, or behind a touching
container) makes it give up and leave that container alone for a while."""
REGROUP_TIMEOUT = 60.0
BACK_OFF_TIME = 2.0
AVOID_FOR = 60.0
LAG_SLOW = 0.03
LAG_REGROUP = 0.08
PUSH_SPEED = 0.8
ARRIVE_DEPTH = 0.03
"""How far inside the loading circle (its true edge, not the pair's lane-shifted goal) a container must be
before the pair turns for the collection circle. A container found that far inside has been loaded, so its
finder takes it straight to collection: pushed towards the loading circle's centre first, it needed a
half-turn among the containers left there, and four loaded ones packed at the circle's edge (12 robots
seed 4)."""
INSIDE_DEPTH = 0.05
"""A stalled container within the collection circle's radius less this of the pair's goal point (on the
circle's far side) counts as delivered: measuring from the goal, not the circle's centre, keeps containers
stalled at the near edge, where they would wall the circle off, from counting."""
COLLECTED_WITHIN = 0.1
"""How close to its goal point in the collection circle a pair takes a container (deep, to leave room)."""
FAR_SIDE = 0.25
"""How far past the collection circle's centre (m, in +y, away from the loading circle) pairs aim."""
STALL_PROGRESS = 0.01
STALL_TIME = 3.0
"""A pair whose container has come no closer to the goal by STALL_PROGRESS metres in STALL_TIME seconds is
stalled; in the collection circle (behind earlier containers, say) that counts as delivered."""
LEFT_NEAR_COLLECTION = 0.4
"""A container found this close outside the collection circle was most likely left there by an earlier pair
after loading (robots cannot see whether it was), so it goes straight to collection."""
REROUTE_AFTER = 10.0
"""Seconds a pair may stay stalled short of its goal before the finder moves the pair to the next lane."""
LATERAL_GAIN = 4.0
LINE_TURN_RATE = 0.3
"""Radians per second: how fast a pushing pair turns its push line. At full push speed (about 0.1 m/s) the
sweep round at the loading circle then has a radius near 0.35 m, inside the 0.5 m circle. At 0.15 rad/s it
was about 0.7 m, and a pair turning north at the circle carried its container on into the east wall, where
no slot behind it can be reached (20 robots seed 4); slowing the pair while it swept kept the turn inside
but packed loaded containers at the circle's edge (10 robots seeds 1 and 4)."""
DETOUR_ANGLE = 1.0
"""Radians: how far a pair whose container has stalled away from both circles turns its push line off the
goal, alternately to either side, for ``DETOUR_TIME``. A container pushed against another one (the camera
sees the two as one blob) needs twice the force a pair has; pushed at this angle it slides off the other
(the containers' contact friction, 0.5, holds below 27 degrees) and the pair takes it on from there. The
thesis's pairs avoid obstacles while they push (6.2, step 7)."""
DETOUR_TIME = 8.0
DETOUR_CLEARANCE = 0.3
"""Metres outside the loading circle beyond which a stalled pair on its way there detours; nearer, or on its
way to collection, it changes lane."""
LANES = np.array([-0.2, 0.0, 0.2, -0.1, 0.1])
"""Sideways offsets (m) of the goal points; a pair starts in its finder's and moves to the next when stalled."""
CONTACT_SLACK = 0.025
"""A pusher touching the container sits about this much ahead of its slot (the slot keeps a 1 cm gap)."""


class PairMemory(NamedTuple):
    """What each robot of the pair transporter carries from one step to the next, as the compiled kernels
    take it (the numpy step keeps the same arrays as attributes of the controller)."""

    state: np.ndarray
    clock: np.ndarray
    unseen: np.ndarray
    peer_silent: np.ndarray
    target: np.ndarray
    last_gps: np.ndarray
    sees: np.ndarray
    pair_blind: np.ndarray
    pair_unseen: np.ndarray
    phase: np.ndarray
    peer: np.ndarray
    side: np.ndarray
    ready: np.ndarray
    lag: np.ndarray
    lane: np.ndarray
    best_distance: np.ndarray
    stalled: np.ndarray
    avoid: np.ndarray
    avoid_until: np.ndarray
    detour: np.ndarray
    detour_until: np.ndarray
    line_offset: np.ndarray
    line_angle: np.ndarray


class PairGeometry(NamedTuple):
    """The scenario's fixed distances that the pair transporter's kernels need: the two circles' centres
    (``goals``, loading then collection) and radii, and the slot geometry round a container."""

    goals: np.ndarray
    collection: np.ndarray
    loading_radius: float
    collection_radius: float
    object_radius: float
    reach: float
    behind: float
    side_offset: float
