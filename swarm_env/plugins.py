"""Parts of one's own, named in a config by import path ("module:Class").

A config that names a fault model, a detector or a mitigation by path, rather than holding
the object, stays plain data: it hashes into the results' config digest, pickles to worker
processes and Ray actors (each imports the path itself) and prints in results. A path into
``__main__`` therefore works only where workers are forked from the process that defined it.
"""

from __future__ import annotations

import importlib
from functools import cache

from swarm_env.errors import ConfigError

DETECTOR: tuple[str, ...] = ("reset", "step")
"""What a detector class must have (``detection.Detector``; ``announced`` and ``announcer`` are set by
``reset``)."""
MITIGATION: tuple[str, ...] = ("assign", "act", "busy")
"""What a mitigation class must have (``recovery.Mitigation``)."""
POLICY: tuple[str, ...] = ("__call__",)
"""What a behaviour-slot policy class must have (``swarm_env.agents.base.Policy``)."""
POLICY_FILES: tuple[str, ...] = (".npz", ".zip")
"""How a saved policy's file name ends (``swarm_env.agents.learned.load_policy``)."""


BUILT_IN_DETECTOR = "swarm_env.detection.exogenous:ExogenousDetector"
"""The detector built when ``detector.implementation`` names none: the thesis's (5.2)."""
BUILT_IN_MITIGATION = "swarm_env.recovery.push_aside:PushAside"
"""The mitigation built when ``detector.mitigation`` names none: the thesis's push-aside (5.4)."""
LEARNED_MITIGATION = "swarm_env.recovery.learned:LearnedMitigation"
"""The mitigation built when ``detector.mitigation`` names a trained policy's file."""


def is_path(name: str) -> bool:
    """Whether ``name`` is an import path ("module:Class") rather than a built-in name."""
    return ":" in name


@cache
def resolve(path: str, field: str, members: tuple[str, ...]) -> type:
    """The class at ``path``, which must have each of ``members`` (refused as ``field`` otherwise)."""
    module_name, _, name = path.partition(":")
    try:
        found: object = importlib.import_module(module_name)
        for part in name.split("."):
            found = getattr(found, part)
    except (ImportError, AttributeError, ValueError) as error:
        raise ConfigError(field, path, f"an importable 'module:Class' ({error})") from error
    wanted = f"a class with {', '.join(members)}"
    if not isinstance(found, type):
        raise ConfigError(field, path, f"{wanted} (this is a {type(found).__name__})")
    missing = [member for member in members if not hasattr(found, member)]
    if missing:
        raise ConfigError(field, path, f"{wanted} (this one has no {', '.join(missing)})")
    return found
