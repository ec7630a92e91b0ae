"""What the step's plug-ins see of a swarm: read-only views, never the simulator.

A detector, a mitigation and a task each take one of these views in place of
the :class:`~swarm_env.simulator.Simulator`, so that a part of one's own
reads exactly what a built-in part reads, and has no attribute to set, no
method that steps or shuts down, and no ground truth but the copy
:meth:`SwarmView.ground_truth` hands out. The view is built once per
simulator and follows it from step to step; its arrays are the simulator's
own, valid until the next step, and not write-protected (a numba kernel
would compile anew for a read-only array): read them and do not write them,
and copy what must be kept.

* :class:`SwarmView`, for detectors (``detection.Detector``) and
  mitigations (``recovery.Mitigation``): what the robots sense (their
  faults included), whether each can move, the radio inboxes, the clock,
  and the env's seeded generator for any randomness.
* :class:`TaskView`, for tasks (``tasks.base.Task``): that, plus the ground
  truth a task is judged by (where the objects are, the floor's zones) and
  this step's wheel commands.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from swarm_env.physics.zones import ZoneMap
    from swarm_env.radio import Inbox

BEARING_SIGMA = 0.05
"""Radians: noise on a receiver's emitter direction (:meth:`SwarmView.locate`)."""


class SwarmView:
    """A detector's or a mitigation's view of one swarm: arrays over robots, the inboxes and the clock."""

    __slots__ = ("_sim",)

    def __init__(self, sim: Any) -> None:
        self._sim = sim

    @property
    def time(self) -> float:
        """Simulated seconds since the episode's start."""
        return self._sim.time

    @property
    def steps(self) -> int:
        """Control steps since the episode's start."""
        return self._sim.steps

    @property
    def dt(self) -> float:
        """Seconds per control step."""
        return self._sim.config.dt

    @property
    def n_robots(self) -> int:
        return self._sim.n_robots

    @property
    def gps(self) -> np.ndarray:
        """(N, 2) what each robot's GPS reads, faults included."""
        return self._sim.gps

    @property
    def compass(self) -> np.ndarray:
        """(N,) what each robot's compass reads (radians), faults included."""
        return self._sim.compass

    @property
    def ir(self) -> np.ndarray:
        """(N, 8) each robot's proximity readings, 0 (nothing) to 1 (touching)."""
        return self._sim.ir

    @property
    def camera(self) -> np.ndarray:
        """(N, 3) each robot's red blob: seen, bearing, apparent width."""
        return self._sim.camera

    @property
    def powered(self) -> np.ndarray:
        """(N,) bool: robots switched on (not shut down, battery not flat)."""
        return self._sim.powered

    @property
    def halted(self) -> np.ndarray:
        """(N,) bool: robots stopped as relays (``recovery = "bridge"``)."""
        return self._sim.halted

    @property
    def inbox(self) -> Inbox:
        """The packets each robot received this step (``radio.Inbox``)."""
        return self._sim.radio.inbox

    @property
    def rng(self) -> np.random.Generator:
        """The env's seeded generator: every random draw of a plug-in comes from it, so a seed fixes the run."""
        return self._sim.rng

    def locate(self, listener: int, sender: int) -> np.ndarray:
        """Where ``listener`` puts ``sender`` (x, y) from the packet it has from it: the receiver's emitter
        direction (``BEARING_SIGMA`` of noise on the true bearing) and the signal-strength distance
        (eq. 5.2, with the radio's strength noise), laid off from the listener's own GPS reading."""
        sim = self._sim
        truth = sim.world.robot_pos
        offset = truth[sender] - truth[listener]
        strength_error = np.exp(sim.config.radio.strength_noise * sim.rng.standard_normal() / 2)
        distance = float(np.hypot(*offset) * strength_error)
        bearing = float(np.arctan2(offset[1], offset[0])) + BEARING_SIGMA * float(sim.rng.standard_normal())
        return sim.gps[listener] + distance * np.array([np.cos(bearing), np.sin(bearing)])

    def ground_truth(self) -> dict[str, Any]:
        """A copy of the true state (``Simulator.ground_truth``): for oracle baselines that bound what any
        detector can do, and for metrics. A detector meant to run on robots must not read it."""
        return self._sim.ground_truth()


class TaskView(SwarmView):
    """A task's view: the swarm's, plus the objects' true positions, the zones and the wheel commands."""

    __slots__ = ()

    @property
    def object_positions(self) -> np.ndarray:
        """(M, 2) where each pushable object truly is."""
        return self._sim.world.object_pos

    @property
    def n_objects(self) -> int:
        return self._sim.world.n_objects

    @property
    def zones(self) -> ZoneMap:
        """The floor's named zones (``physics.zones.ZoneMap``)."""
        return self._sim.zones

    @property
    def commands(self) -> np.ndarray:
        """(N, 2) the wheel commands of this step, in [-1, 1], before motor faults."""
        return self._sim.commands
