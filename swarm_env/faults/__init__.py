"""Hardware faults (thesis 5.3, 7.3, A.5): what fails, how, and where it acts.

- :mod:`~swarm_env.faults.spec`: :class:`FaultSpec`, a scenario's description of a fault.
- :mod:`~swarm_env.faults.models`: :class:`FaultModel`, the interface every fault mode has,
  built-in or one's own, and :class:`Strike`, the robots and faults it is handed.
- :mod:`~swarm_env.faults.modes`: the built-in modes, one fault model each.
- :mod:`~swarm_env.faults.examples`: three fault models of one's own, none in the thesis.
- :mod:`~swarm_env.faults.injector`: :class:`FaultInjector`, which applies an episode's faults at
  the device boundary.
"""

from swarm_env.faults.injector import FaultInjector
from swarm_env.faults.models import FaultModel, Onset, Strike
from swarm_env.faults.spec import DEVICES, MODES, ONSETS, FaultSpec, check_faults, gps_fault

__all__ = ["DEVICES", "MODES", "ONSETS", "FaultInjector", "FaultModel", "FaultSpec", "Onset", "Strike",
           "check_faults", "gps_fault"]
