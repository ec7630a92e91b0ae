"""Exogenous fault detection: robots diagnose each other over the radio (thesis 5.2, 7.4, 9.2).

- :mod:`~swarm_env.detection.base`: :class:`Detector`, what the simulator needs of a detector, and
  :class:`Event`, what one reports.
- :mod:`~swarm_env.detection.exogenous`: :class:`ExogenousDetector`, the thesis's detector.
- :mod:`~swarm_env.detection.distance`, :mod:`~swarm_env.detection.confirmation`,
  :mod:`~swarm_env.detection.motion`: its checks as compiled kernels, beside the numpy methods
  they equal; :mod:`~swarm_env.detection.tables` names the state arrays they share.
"""

from swarm_env.detection.base import DIAGNOSES, Detector, Event
from swarm_env.detection.exogenous import ExogenousDetector

__all__ = ["DIAGNOSES", "Detector", "Event", "ExogenousDetector"]
