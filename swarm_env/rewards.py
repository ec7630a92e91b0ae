"""The wander slot's shaped reward (docs/learning.md, "The wander reward").

The task's own reward (a delivery, shared by the swarm) comes seconds after
the search that made it possible, and only to a robot that was no longer
searching, so a policy in the wander slot gets its signal from the search
itself. Each step a robot spends in the slot earns:

* ``cell`` for each floor cell of ``cell_size`` metres it enters for the first
  time since it entered the slot (new area covered, from its true position);
* ``found`` when it leaves the slot because the state machine took it over
  for the task (its camera saw an unclaimed object, or it answered a call
  for help): the search succeeded;
* ``-contact`` while its strongest IR reading is above ``touch`` (it is
  pressed against a wall, a robot or an object, which wastes the step and
  shoves what it touches).

A segment of slot time ends when the robot leaves the slot; ``found`` makes
finding quickly worth more, under the discount, than covering area slowly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarm_env.config import check_non_negative, check_positive


@dataclass(frozen=True)
class WanderReward:
    """The weights and the grid of the wander slot's reward."""

    cell: float = 0.05
    found: float = 1.0
    contact: float = 0.02
    touch: float = 0.6
    cell_size: float = 0.1

    def __post_init__(self) -> None:
        for name in ("cell", "found", "contact", "touch"):
            check_non_negative(f"reward.{name}", getattr(self, name))
        check_positive("reward.cell_size", self.cell_size)


class WanderCoverage:
    """The cells each robot of one arena has entered since it entered the slot, and its reward per step."""

    def __init__(self, reward: WanderReward, n_robots: int, arena_size: float) -> None:
        self.reward = reward
        self.side = max(1, int(np.ceil(arena_size / reward.cell_size)))
        self.visited = np.zeros((n_robots, self.side * self.side), dtype=bool)
        self._rows = np.arange(n_robots)

    def cells(self, position: np.ndarray) -> np.ndarray:
        """The cell index of each position (N, 2), clipped to the grid (a robot sits inside the walls)."""
        index = np.floor(position / self.reward.cell_size).astype(np.intp)
        np.minimum(index, self.side - 1, out=index)
        np.maximum(index, 0, out=index)
        return index[:, 0] * self.side + index[:, 1]

    def enter(self, robots: np.ndarray, position: np.ndarray) -> None:
        """``robots`` (bool, N) enter the slot at ``position``: their memory starts with the cell they are in."""
        self.visited[robots] = False
        cells = self.cells(position)
        self.visited[self._rows[robots], cells[robots]] = True

    def step(self, acted: np.ndarray, found: np.ndarray, position: np.ndarray, ir: np.ndarray) -> np.ndarray:
        """This step's reward (N,) for the robots that ``acted`` in the slot; ``found`` are those of them the
        task took over; ``position`` is where each robot is now, ``ir`` its readings."""
        w = self.reward
        cells = self.cells(position)
        new = acted & ~self.visited[self._rows, cells]
        self.visited[self._rows[new], cells[new]] = True
        reward = w.cell * new - w.contact * (acted & (ir.max(axis=1) > w.touch)) + w.found * (acted & found)
        return reward.astype(np.float32)
