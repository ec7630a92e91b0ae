"""What controllers see, know and return.

A controller is a function of what each robot perceives (its observation
row and its radio inbox) to what each robot does (wheel commands and the
payload of its next broadcast), for all robots at once. It never reads the
simulator's ground truth.

:class:`Knowledge` is what a robot's designer builds in: the arena size, the
zones, the size of the objects, its own sensors' geometry. It is derived
from the scenario config, not from the simulation state.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from swarm_env import compiled
from swarm_env.agents import messages
from swarm_env.config import ScenarioConfig, ZoneConfig
from swarm_env.observation import ObservationLayout
from swarm_env.radio import Inbox


@dataclass(frozen=True)
class Knowledge:
    """A priori facts a controller may use."""

    n_robots: int
    arena_size: float
    zones: dict[str, ZoneConfig]
    object_radius: float
    robot_radius: float
    camera_half_fov: float
    payload_size: int
    dt: float
    layout: ObservationLayout
    wander_speed: float | None = None
    """The Braitenberg wander's speed with nothing in sight (``ScenarioConfig.wander_speed``)."""

    @classmethod
    def from_config(cls, config: ScenarioConfig) -> Knowledge:
        return cls(
            n_robots=config.n_robots,
            arena_size=config.arena_size,
            zones={zone.name: zone for zone in config.zones},
            object_radius=config.objects.radius if config.objects else 0.0,
            robot_radius=config.robot.radius,
            camera_half_fov=config.sensors.camera_half_fov,
            payload_size=config.radio.payload_size,
            dt=config.dt,
            layout=ObservationLayout(config),
            wander_speed=config.wander_speed,
        )


def state_set(n_states: int, *members: int) -> np.ndarray:
    """A lookup table for "the state is one of ``members``": ``table[states]`` is a bool array.

    One fancy index per step, where ``np.isin`` costs tens of microseconds on a dozen robots.
    """
    table = np.zeros(n_states, dtype=bool)
    table[list(members)] = True
    return table


def glimpse_columns(knowledge: Knowledge) -> tuple[int, int, int, int, int]:
    """Where a compiled controller finds its fields in an observation row (``perception.glimpse``): the IR
    block's start and stop, and the starts of GPS, compass and camera."""
    at = knowledge.layout.slices
    return at["ir"].start, at["ir"].stop, at["gps"].start, at["compass"].start, at["camera"].start


@dataclass
class Command:
    """What every robot does this step: wheel commands (N, 2) and broadcast payload (N, P)."""

    wheels: np.ndarray
    payload: np.ndarray


class Controller(Protocol):
    """A swarm controller: reset once per episode, then one call per step."""

    def reset(self, knowledge: Knowledge, rng: np.random.Generator) -> None:
        """Prepare for a new episode."""

    def act(self, obs: np.ndarray, inbox: Inbox) -> Command:
        """Commands for all robots from their observations (N, D) and inboxes."""


class KernelStep:
    """A scripted controller whose compiled step runs as one kernel where ``compiled.LIBM_MATH`` lets
    ``sin``, ``cos`` and ``atan2`` into kernels (``_act_one_kernel``), and otherwise as several, with numpy
    taking those between them (``_act_split``)."""

    k: Knowledge
    wander: Policy
    _columns: tuple[int, int, int, int, int]
    """Where the kernel finds its fields in an observation row (:func:`glimpse_columns`)."""

    def _act_one_kernel(self, obs: np.ndarray, inbox: Inbox) -> Command:
        """The step as one kernel (:meth:`_one_kernel`), with the wander slot's command taken first."""
        k = self.k
        command = self.wander(obs)
        payload = messages.empty_payload(k.n_robots, k.payload_size)
        self._one_kernel((obs, self._columns, k.camera_half_fov), messages.mail(inbox), (command, payload))
        return Command(wheels=command, payload=payload)

    def _one_kernel(self, reading: tuple, mail: tuple, out: tuple[np.ndarray, np.ndarray]) -> None:
        """Run the controller's whole-step kernel on ``reading`` (the observation, its columns and the
        camera's half field of view) and ``mail`` (``messages.mail``), into ``out``: the command (holding
        the wander behaviour's) and the payload (zeroed)."""
        raise NotImplementedError

    def _act_split(self, obs: np.ndarray, inbox: Inbox) -> Command:
        """The step as several kernels, with numpy's angles, cosines and sines between them."""
        raise NotImplementedError

    def _act_compiled(self, obs: np.ndarray, inbox: Inbox) -> Command:
        if compiled.LIBM_MATH:
            return self._act_one_kernel(obs, inbox)
        return self._act_split(obs, inbox)


@runtime_checkable
class ReportsStats(Protocol):
    """A controller that also keeps counters of its own, which ``train/episode.py`` adds to the run row."""

    def stats(self) -> dict[str, int]:
        """The counters so far this episode, by column name."""


class Policy(Protocol):
    """A behaviour slot: observations (N, D) to wheel commands (N, 2), e.g. wander."""

    def __call__(self, obs: np.ndarray) -> np.ndarray: ...
