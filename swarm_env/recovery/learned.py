"""The mitigation slot filled by a trained policy (docs/learning.md, "The mitigation drills").

Under ``recovery="push"`` the detector hands each shut-down robot to a
mitigator (the announcer, or the nearest free robot that heard it). Here a
policy trained by ``swarm-env train mitigation`` drives the mitigator
instead of the thesis's scripted push (5.4, :class:`PushAside`). It starts
from the same estimate of where the faulty robot is (bearing and signal
strength of its last packet, ``SwarmView.locate``) and sees
:func:`mitigation_features`: its own IR, GPS and compass, the estimate in its
own frame, how far that estimate lies from its nearest wall and in which
direction, and how long the job has run. It returns wheel commands and a
third value: above 0 for ``RELEASE_STEPS`` steps in a row, it lets go, and
the task controller gets the robot back. A job runs at least ``MIN_JOB``
seconds and at most ``timeout``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from swarm_env.config import ScenarioConfig
from swarm_env.errors import ConfigError
from swarm_env.plugins import POLICY_FILES
from swarm_env.policy import MlpPolicy, load_policy

if TYPE_CHECKING:
    from swarm_env.views import SwarmView

N_FEATURES = 18
N_ACTIONS = 3
"""Left and right wheel commands, and the release value (> 0 ends the job)."""
RELEASE_STEPS = 8
"""Steps in a row the release value must stay above 0 for the mitigator to let go."""
MIN_JOB = 10.0
"""Seconds a job runs before a release counts: time for the mitigator to reach the faulty robot and push
it. With 1 s, PPO learned to let go at once, before it had ever pushed (docs/learning.md)."""
TIMEOUT = 60.0
"""Seconds after which a job ends whatever the policy says."""
_NORMALS = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]])


def held_release(
    releasing: np.ndarray, release_value: np.ndarray, elapsed: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The release rule: each job's count of steps in a row with its release value above 0, and whether it
    lets go now (``RELEASE_STEPS`` in a row, once the job has run ``MIN_JOB`` seconds)."""
    releasing = np.where(release_value > 0.0, releasing + 1, 0)
    return releasing, (releasing >= RELEASE_STEPS) & (elapsed >= MIN_JOB)


def nearest_wall(points: np.ndarray, arena_size: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """The gap (m) between a robot at each of ``points`` (M, 2) and its nearest wall, and that wall's
    outward normal (M, 2)."""
    gaps = np.column_stack((points[:, 0], arena_size - points[:, 0], points[:, 1], arena_size - points[:, 1]))
    side = gaps.argmin(axis=1)
    return gaps[np.arange(len(points)), side] - radius, _NORMALS[side]


def mitigation_features(
    ir: np.ndarray, gps: np.ndarray, heading: np.ndarray, target: np.ndarray, elapsed: np.ndarray,
    arena_size: float, radius: float, timeout: float = TIMEOUT,
) -> np.ndarray:
    """The mitigation policy's input (M, 18) float32 for M mitigators: IR (8); GPS with the walls at -1 and
    1 (2); cos and sin of the heading (2); the faulty robot's estimated position relative to the
    mitigator, metres ahead and to its right (2); that estimate's gap to its nearest wall (1) and the wall's
    outward normal in the mitigator's frame (2); the job's time over ``timeout`` (1)."""
    cos, sin = np.cos(heading), np.sin(heading)
    offset = target - gps
    ahead = offset[:, 0] * cos + offset[:, 1] * sin
    right = -offset[:, 0] * sin + offset[:, 1] * cos
    gap, normal = nearest_wall(target, arena_size, radius)
    normal_ahead = normal[:, 0] * cos + normal[:, 1] * sin
    normal_right = -normal[:, 0] * sin + normal[:, 1] * cos
    columns = (ir, gps * (2.0 / arena_size) - 1.0, cos[:, None], sin[:, None], ahead[:, None], right[:, None],
               gap[:, None], normal_ahead[:, None], normal_right[:, None], (elapsed / timeout)[:, None])
    return np.concatenate(columns, axis=1).astype(np.float32)


class LearnedMitigation:
    """A trained policy in the mitigation slot, one job per mitigator (``swarm_env.recovery.Mitigation``)."""

    def __init__(self, config: ScenarioConfig, policy: MlpPolicy | None = None, timeout: float = TIMEOUT) -> None:
        """Built from the scenario config, as a mitigation of one's own is: the policy is the file that
        ``detector.mitigation`` names, unless one is handed in."""
        if policy is None:
            name = config.detector.mitigation if config.detector is not None else None
            if name is None or not name.endswith(POLICY_FILES):
                raise ConfigError("detector.mitigation", name, f"a trained policy's file ({', '.join(POLICY_FILES)})")
            policy = load_policy(name)
        if policy.n_inputs != N_FEATURES:
            raise ConfigError("detector.mitigation", f"a policy of {policy.n_inputs} inputs",
                              f"a mitigation policy: {N_FEATURES} inputs, {N_ACTIONS} outputs")
        self.policy = policy
        self.arena_size = config.arena_size
        self.radius = config.robot.radius
        self.timeout = timeout
        self.robot = np.zeros(0, dtype=np.intp)
        self.target = np.zeros((0, 2))
        self.started = np.zeros(0)
        self.releasing = np.zeros(0, dtype=np.int64)
        """Steps in a row each job's release value has been above 0."""
        self.ended_by: dict[int, str] = {}
        """Why each mitigator's last job ended: ``released``, ``timeout`` or ``stopped``."""

    def assign(self, view: SwarmView, mitigator: int, faulty: int) -> None:
        self.robot = np.append(self.robot, mitigator)
        self.target = np.vstack((self.target, view.locate(mitigator, faulty)))
        self.started = np.append(self.started, view.time)
        self.releasing = np.append(self.releasing, 0)

    def busy(self) -> np.ndarray:
        return self.robot.copy()

    def act(self, view: SwarmView) -> tuple[np.ndarray, np.ndarray]:
        moving = view.powered[self.robot] & ~view.halted[self.robot]
        self._end(~moving, "stopped")
        if not len(self.robot):
            return self.robot.copy(), np.zeros((0, 2))
        elapsed = view.time - self.started
        features = mitigation_features(view.ir[self.robot], view.gps[self.robot], view.compass[self.robot],
                                       self.target, elapsed, self.arena_size, self.radius, self.timeout)
        actions = self.policy(features)
        self.releasing, released = held_release(self.releasing, actions[:, 2], elapsed)
        late = ~released & (elapsed >= self.timeout)
        working = ~(released | late)
        robots, wheels = self.robot[working], actions[working, :2].astype(float)
        self._end(released, "released", late, "timeout")
        return robots, wheels

    def _end(self, *pairs: np.ndarray | str) -> None:
        """End the jobs of each (mask, reason) pair, noting the reason (a loop over the few that end)."""
        ending = np.zeros(len(self.robot), dtype=bool)
        for mask, reason in zip(pairs[::2], pairs[1::2], strict=True):
            for robot in self.robot[mask]:
                self.ended_by[int(robot)] = str(reason)
            ending |= mask
        keep = ~ending
        self.robot, self.target, self.started = self.robot[keep], self.target[keep], self.started[keep]
        self.releasing = self.releasing[keep]
