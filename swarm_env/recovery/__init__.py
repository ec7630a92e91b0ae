"""Recovery after a fault is announced (thesis 5.4, 7.4, chapter 8).

- :mod:`~swarm_env.recovery.base`: :class:`Mitigation`, the slot that drives a mitigator.
- :mod:`~swarm_env.recovery.push_aside`: :class:`PushAside`, the thesis's scripted push-aside.
- :mod:`~swarm_env.recovery.learned`: :class:`LearnedMitigation`, a trained policy in the slot.
- :mod:`~swarm_env.recovery.assignment`: which robot becomes a shut-down robot's mitigator.

Which recovery follows an announcement (shutdown, push-aside, relay bridge) is the scenario's
``detector.recovery``; the simulator carries it out.
"""

from swarm_env.recovery.base import END_REASONS, Mitigation
from swarm_env.recovery.learned import LearnedMitigation
from swarm_env.recovery.push_aside import PushAside

__all__ = ["END_REASONS", "LearnedMitigation", "Mitigation", "PushAside"]
